// Mesh files that broke the reader (issue 21, item 7): each hostile file is written here at run
// time and given to the trackbench program as a robot's collision mesh, which must refuse it with
// one line naming the URDF line, the link, the mesh and what is wrong, and exit 2, where it used
// to crash inside assimp, hang, run to gigabytes or drive on with no collision at all. The
// COLLADA pre-scan (sim/collada_guard.h) is checked on its own too, and files within its limits
// still load.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>

#include "cli_helpers.h"
#include "core/error.h"
#include "sim/collada_guard.h"
#include "sim/mesh_file.h"
#include "sim/package_path.h"
#include "sim/robot_model.h"
#include "tests/support/test_paths.h"

namespace trackbench::mesh_guard {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::kSource;
using testing::run_cli;
using testing::write_text;

using testing::error_of;

// The 1-based line of `text` at byte `at`.
int line_at(const std::string& text, std::size_t at) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// A COLLADA file of one triangle (geometry "g", 1 m along each axis) with the given
// <library_nodes> content and <visual_scene id="s"> content.
std::string collada(const std::string& library_nodes, const std::string& scene, const std::string& unit_m = "1") {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter=")" +
         unit_m + R"("/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="9">1 0 0 0 1 0 0 0 1</float_array>
<technique_common><accessor source="#pa" count="3" stride="3">
<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
</accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
<library_nodes>
)" + library_nodes +
         R"(</library_nodes>
<library_visual_scenes><visual_scene id="s">
)" + scene +
         R"(</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

// A package "hostile" in ws/ with a robot whose base_link collides through meshes/NAME: two
// sphere wheels and a caster, so that only the mesh can be wrong.
struct HostileRobot {
  fs::path ws, urdf, meshes;
  std::string uri;  // as the URDF writes it
};

HostileRobot hostile_robot(const std::string& test, const std::string& mesh, const std::string& scale = "") {
  const fs::path dir = fresh_dir(test);
  HostileRobot r{dir / "ws", dir / "ws" / "hostile" / "urdf" / "r.urdf", dir / "ws" / "hostile" / "meshes",
                 mesh.rfind("package://", 0) == 0 ? mesh : "package://hostile/meshes/" + mesh};
  fs::create_directories(r.meshes);
  fs::create_directories(r.urdf.parent_path());
  write_text(r.ws / "hostile" / "package.xml", "<package format=\"2\"><name>hostile</name></package>\n");
  const std::string inertia = R"(<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>)";
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"hostile\">\n  <link name=\"base_link\">\n"
    << "    <inertial><mass value=\"2\"/>" << inertia << "</inertial>\n"
    << "    <collision><geometry><mesh filename=\"" << r.uri << "\""
    << (scale.empty() ? "" : " scale=\"" + scale + "\"") << "/></geometry></collision>\n  </link>\n";
  for (const std::string side : {"left", "right"})
    u << "  <link name=\"" << side << "_wheel\"><inertial><mass value=\"0.2\"/>" << inertia
      << "</inertial><collision><geometry><sphere radius=\"0.06\"/></geometry></collision></link>\n"
      << "  <joint name=\"" << side << "_wheel_joint\" type=\"continuous\"><parent link=\"base_link\"/><child link=\""
      << side << "_wheel\"/><origin xyz=\"0 " << (side == "left" ? "0.2" : "-0.2")
      << " 0\"/><axis xyz=\"0 1 0\"/></joint>\n";
  u << "</robot>\n";
  write_text(r.urdf, u.str());
  return r;
}

// Runs the straight scenario on the robot; the output folder must not appear.
testing::CliResult run_hostile(const HostileRobot& r) {
  const fs::path out = r.ws.parent_path() / "out";
  auto result = run_cli("run " + kSource + "/scenarios/open_loop_straight.yaml --quiet --out " + out.string() +
                        " --set robot.urdf=" + r.urdf.string() + " --set robot.package_path=[" + r.ws.string() + "]");
  EXPECT_FALSE(fs::exists(out));
  return result;
}

// The one line a refused collision mesh gives: the URDF's <mesh> line, the link, the URI, `what`.
std::string refused_line(const HostileRobot& r, const std::string& what) {
  return r.urdf.string() + ":5: link 'base_link' collision 0: mesh '" + r.uri + "': " + what + "\n";
}

// ---- the pre-scan on its own -----------------------------------------------------------------

TEST(ColladaGuard, AnOrdinaryFilePassesWhateverEncodingItDeclaresAndWithABom) {
  const std::string plain = collada("", "<node id=\"n\"><instance_geometry url=\"#g\"/></node>\n");
  EXPECT_NO_THROW(check_collada_text(plain));
  EXPECT_NO_THROW(check_collada_text("\xEF\xBB\xBF" + plain));
  // An encoding expat does not know, and a byte that is not UTF-8 in a name: the structure is read.
  std::string odd = plain;
  odd.replace(odd.find("utf-8"), 5, "windows-1252");
  odd.replace(odd.find("<node id=\"n\""), 12,
              "<node id=\"n\" name=\"K\xE4"
              "fer\"");
  EXPECT_NO_THROW(check_collada_text(odd));
}

TEST(ColladaGuard, BrokenXmlADoctypeAndAHugeCountAreRefusedWithTheirLine) {
  EXPECT_EQ(error_of([] { check_collada_text("<COLLADA>\n<node>\n</COLLADA>\n"); }),
            "line 3: not well-formed XML (mismatched tag)");
  EXPECT_EQ(error_of([] {
              check_collada_text("<?xml version=\"1.0\"?>\n<!DOCTYPE lol [<!ENTITY a \"aaaa\">]>\n<COLLADA/>\n");
            }),
            "line 2: a DOCTYPE (COLLADA files have none, and trackbench reads no XML entities)");
  // No array of a file can have more items than the file has bytes; assimp reserves by count.
  std::string big = collada("", "");
  big.replace(big.find("count=\"9\""), 9, "count=\"0xFFFFFFFF\"");
  EXPECT_EQ(error_of([&] { check_collada_text(big); }),
            "line 5: <float_array count=\"0xFFFFFFFF\"> counts more items than the file's " +
                std::to_string(big.size()) + " bytes could hold");
}

TEST(ColladaGuard, AnIndexListWithAnythingButWholeNumbersIsRefused) {
  // The mesh fuzz target's finding (fuzz/regressions/mesh/collada-index-list-garbage-oom): assimp
  // 5.2 read <p>0VERTEX 1 2 3</p> into indices it then allocated 2 GiB for.
  // (Its first byte picks the format for the fuzz target: the file is the rest.)
  const std::string found = read_text(kSource + "/fuzz/regressions/mesh/collada-index-list-garbage-oom").substr(1);
  const std::string what = error_of([&] { check_collada_text(found); });
  EXPECT_NE(what.find(": an index list holds 'V': a COLLADA primitive's <p>, <vcount>, <v> and <h> hold whole "
                      "numbers only"),
            std::string::npos)
      << what;
  EXPECT_EQ(what.rfind("line ", 0), 0u) << what;
  // Whole numbers across lines and tabs pass.
  std::string fine = found;
  fine.replace(fine.find("0VERTEX 1 2 3"), 13, "0\t1\n2 3");
  EXPECT_NO_THROW(check_collada_text(fine));
}

TEST(ColladaGuard, AnArrayWithoutItsCountIsRefused) {
  // The mesh fuzz target's finding (fuzz/regressions/mesh/collada-array-without-count-segv): a
  // <float_array> without count="" took assimp 5.2 through a null pointer.
  const std::string found = read_text(kSource + "/fuzz/regressions/mesh/collada-array-without-count-segv").substr(1);
  const std::string what = error_of([&] { check_collada_text(found); });
  EXPECT_NE(what.find(": <float_array> without its count=\"\" (COLLADA arrays say how many items they hold)"),
            std::string::npos)
      << what;
  EXPECT_EQ(what.rfind("line 7: ", 0), 0u) << what;
  // And one whose count is not the number of items (count=" stride=12" reads as 0 to assimp).
  const std::string zero =
      read_text(kSource + "/fuzz/regressions/mesh/collada-array-count-not-a-number-segv").substr(1);
  EXPECT_EQ(error_of([&] { check_collada_text(zero); }),
            "line 7: <float_array count=\"0\"> holds 12 items (COLLADA arrays hold as many as they say)");
}

TEST(ColladaGuard, ElementsNestedMoreThan512DeepAreRefused) {
  std::string deep = "<COLLADA>";
  for (int i = 0; i < 600; ++i) deep += "\n<extra>";
  EXPECT_EQ(error_of([&] { check_collada_text(deep); }),
            "line 513: XML elements nested more than 512 deep (docs/outputs.md, Limits)");
}

TEST(ColladaGuard, AChainOfInstancesMoreThan256DeepIsRefusedAtTheFirstNodeThatIsTooDeep) {
  // c0 instances c1, ..., c299 holds the triangle: c_k has 299 - k levels below it, and c42 is the
  // first (walking up from c299) with more than 256.
  std::string nodes;
  for (int k = 0; k < 300; ++k)
    nodes +=
        "<node id=\"c" + std::to_string(k) + "\">" +
        (k < 299 ? "<instance_node url=\"#c" + std::to_string(k + 1) + "\"/>" : "<instance_geometry url=\"#g\"/>") +
        "</node>\n";
  const std::string text = collada(nodes, "<node id=\"n\"><instance_node url=\"#c0\"/></node>\n");
  EXPECT_EQ(error_of([&] { check_collada_text(text); }),
            "line " + std::to_string(line_at(text, text.find("<node id=\"c42\""))) +
                ": node 'c42' has nodes more than 256 levels below it once its <instance_node>s are expanded "
                "(docs/outputs.md, Limits)");
}

TEST(ColladaGuard, AReferenceByNameIsFollowedAsAssimpFollowsIt) {
  // "#b" is no library id, so assimp finds the scene's node named b: a's instance of it is a cycle.
  const std::string text = collada("", "<node id=\"a\" name=\"b\">\n<instance_node url=\"#b\"/></node>\n");
  EXPECT_EQ(error_of([&] { check_collada_text(text); }),
            "line " + std::to_string(line_at(text, text.find("<instance_node url=\"#b\""))) +
                ": <instance_node url=\"#b\"> puts node 'a' inside itself");
  // A library node of that id is taken first, and is no cycle (a scene node may share its name).
  EXPECT_NO_THROW(check_collada_text(collada("<node id=\"b\"><instance_geometry url=\"#g\"/></node>\n",
                                             "<node id=\"a\" name=\"b\"><instance_node url=\"#b\"/></node>\n")));
}

TEST(ColladaGuard, InstancesWithinTheLimitsStillLoadEveryCopy) {
  // A part in the library, instanced ten times, each copy one 1 m triangle moved along x.
  std::string scene;
  for (int i = 0; i < 10; ++i)
    scene += "<node id=\"copy" + std::to_string(i) + "\"><translate>" + std::to_string(2 * i) +
             " 0 0</translate><instance_node url=\"#part\"/></node>\n";
  const fs::path dir = fresh_dir("mesh_guard_instances");
  const std::string file =
      write_text(dir / "ten.dae", collada("<node id=\"part\"><instance_geometry url=\"#g\"/></node>\n", scene));
  const auto mesh = load_mesh_file(file);
  EXPECT_EQ(mesh->triangles.size(), 10u);
  EXPECT_NEAR(mesh->bounds().max().x(), 19.0, 1e-6);
}

TEST(ColladaGuard, AZipArchiveNamedDaeIsRefused) {
  // assimp would read the COLLADA file inside it, which the pre-scan never saw.
  const fs::path dir = fresh_dir("mesh_guard_zip");
  const std::string file = write_text(dir / "m.dae", std::string("PK\x03\x04", 4) + "rest of an archive");
  EXPECT_EQ(error_of([&] { load_mesh_file(file); }), "a zip archive (a zipped COLLADA .zae is not supported: unzip it)");
}

// ---- hostile files through the program -------------------------------------------------------

TEST(HostileMesh, ANodeThatInstancesItselfIsOneLine) {
  const HostileRobot r = hostile_robot("mesh_guard_self", "self.dae");
  const std::string text = collada("", "<node id=\"self\">\n<instance_node url=\"#self\"/>\n</node>\n");
  write_text(r.meshes / "self.dae", text);
  const auto result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output,
            refused_line(r, (r.meshes / "self.dae").string() + ": line " +
                                std::to_string(line_at(text, text.find("<instance_node url=\"#self\""))) +
                                ": <instance_node url=\"#self\"> puts node 'self' inside itself"));
}

TEST(HostileMesh, NodesNested5000To200000DeepAreOneLineBeforeAssimpReadsThem) {
  // 10,000 and 200,000 levels crashed assimp's recursive reader; 5,000 got through it to our own
  // walk. Each is now refused at its 257th <node>.
  for (const int depth : {5000, 10000, 200000}) {
    const std::string name = "deep" + std::to_string(depth) + ".dae";
    const HostileRobot r = hostile_robot("mesh_guard_deep_" + std::to_string(depth), name);
    std::string nodes;
    for (int i = 0; i < depth; ++i) nodes += "<node id=\"d" + std::to_string(i) + "\">\n";
    nodes += "<instance_geometry url=\"#g\"/>\n";
    for (int i = 0; i < depth; ++i) nodes += "</node>\n";
    const std::string text = collada("", nodes);
    write_text(r.meshes / name, text);
    const auto result = run_hostile(r);
    EXPECT_EQ(result.exit_code, 2) << depth;
    EXPECT_EQ(result.output, refused_line(r, (r.meshes / name).string() + ": line " +
                                                 std::to_string(line_at(text, text.find("<node id=\"d256\""))) +
                                                 ": <node>s nested more than 256 deep (docs/outputs.md, Limits)"));
  }
}

TEST(HostileMesh, EightLevelsOfTenfoldInstancesAreRefusedBeforeAnyIsBuilt) {
  // A 3 kB file that stands for 10^8 nodes: assimp built them for 40 s, to 7.85 GB and bad_alloc.
  // L7 holds the triangle; L_k instances L_k+1 ten times, so L2 is the first with more than
  // 100,000 nodes below it.
  std::string nodes;
  for (int k = 0; k < 8; ++k) {
    nodes += "<node id=\"L" + std::to_string(k) + "\">";
    for (int i = 0; i < 10 && k < 7; ++i) nodes += "<instance_node url=\"#L" + std::to_string(k + 1) + "\"/>";
    if (k == 7) nodes += "<instance_geometry url=\"#g\"/>";
    nodes += "</node>\n";
  }
  const std::string text = collada(nodes, "<node id=\"root\"><instance_node url=\"#L0\"/></node>\n");
  ASSERT_LT(text.size(), 4000u);
  const HostileRobot r = hostile_robot("mesh_guard_fanout", "fanout.dae");
  write_text(r.meshes / "fanout.dae", text);
  const auto result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, refused_line(r, (r.meshes / "fanout.dae").string() + ": line " +
                                               std::to_string(line_at(text, text.find("<node id=\"L2\""))) +
                                               ": node 'L2' stands for more than 100000 nodes once its "
                                               "<instance_node>s are expanded (docs/outputs.md, Limits)"));
}

TEST(HostileMesh, AnObjWhoseMtlIsAFifoIsOneLineNotAHang) {
  const HostileRobot r = hostile_robot("mesh_guard_fifo_mtl", "m.obj");
  write_text(r.meshes / "m.obj", "mtllib paint.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\nf 1 2 3\n");
  ASSERT_EQ(::mkfifo((r.meshes / "paint.mtl").c_str(), 0600), 0);
  const auto result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output,
            refused_line(r, (r.meshes / "m.obj").string() + ": names " + (r.meshes / "paint.mtl").string() +
                                ", which is a FIFO, not a regular file"));
}

TEST(HostileMesh, AnObjWhoseMaterialLibraryIsBinaryIsOneLine) {
  // The mesh fuzz target's finding (fuzz/regressions/mesh/obj-mtllib-binary-segv): an OBJ whose
  // mtllib names a binary file (there, an STL beside it) crashed assimp 5.2's MTL reader.
  const auto dir = testing::fresh_dir("hostile_mtl_binary");
  std::string stl(84, '\0');
  stl.replace(0, 9, "binarySTL");
  testing::write_text(dir / "paint.mtl", stl);
  const std::string obj = testing::write_text(
      dir / "m.obj", "mtllib paint.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl paint\nf 1 2 3\n");
  const std::string what = error_of([&] { load_mesh_file(obj); });
  EXPECT_NE(what.find("names " + (dir / "paint.mtl").string() +
                      ", which is not a text file (byte 0 at offset 9): a material library is text"),
            std::string::npos)
      << what;
  // A text library still loads.
  testing::write_text(dir / "paint.mtl", "newmtl paint\nKd 0.9 0.8 0.1\n");
  EXPECT_EQ(load_mesh_file(obj)->triangles.size(), 1u);
}

TEST(HostileMesh, AMeshThatIsAFifoOrAFolderIsOneLine) {
  const HostileRobot r = hostile_robot("mesh_guard_fifo_mesh", "m.stl");
  ASSERT_EQ(::mkfifo((r.meshes / "m.stl").c_str(), 0600), 0);
  auto result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, refused_line(r, (r.meshes / "m.stl").string() + ": is a FIFO, not a regular file"));
  fs::remove(r.meshes / "m.stl");
  fs::create_directory(r.meshes / "m.stl");
  result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, refused_line(r, (r.meshes / "m.stl").string() + ": is a folder, not a regular file"));
}

TEST(HostileMesh, AScaleOf1e20IsRefusedInsteadOfSilentlyNoCollision) {
  const HostileRobot r = hostile_robot("mesh_guard_scale", "part.stl", "1e20 1e20 1e20");
  write_text(r.meshes / "part.stl",
             "solid p\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.25 0 0\nvertex 0 0.25 0\nendloop\n"
             "endfacet\nendsolid p\n");
  const auto result = run_hostile(r);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, refused_line(r, (r.meshes / "part.stl").string() +
                                               ": scaled by '1e20 1e20 1e20', a vertex is 2.5e+19 m from the mesh's "
                                               "origin along an axis, more than 1000 m (docs/outputs.md, Limits)"));
}

TEST(HostileMesh, AColladaUnitOf1e30OrAVertexNear6e37IsRefused) {
  {
    const HostileRobot r = hostile_robot("mesh_guard_unit", "unit.dae");
    write_text(r.meshes / "unit.dae", collada("", "<node id=\"n\"><instance_geometry url=\"#g\"/></node>\n", "1e30"));
    const auto result = run_hostile(r);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_EQ(result.output, refused_line(r, (r.meshes / "unit.dae").string() +
                                                 ": a vertex is 1e+30 m from the mesh's origin along an axis, more "
                                                 "than 1000 m (docs/outputs.md, Limits)"));
  }
  {
    const HostileRobot r = hostile_robot("mesh_guard_huge_vertex", "huge.stl");
    write_text(r.meshes / "huge.stl",
               "solid p\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 6.8e37 0 0\nvertex 0 1 0\nendloop\n"
               "endfacet\nendsolid p\n");
    const auto result = run_hostile(r);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_EQ(result.output, refused_line(r, (r.meshes / "huge.stl").string() +
                                                 ": a vertex is 6.8e+37 m from the mesh's origin along an axis, more "
                                                 "than 1000 m (docs/outputs.md, Limits)"));
  }
}

TEST(HostileMesh, APackagePathCannotLeadOutOfThePackage) {
  for (const std::string rest : {"../../x.stl", "meshes/../../../x.stl", "/etc/x.stl"}) {
    const HostileRobot r = hostile_robot("mesh_guard_escape", "package://hostile/" + rest);
    write_text(r.ws.parent_path() / "x.stl", "solid x\nendsolid x\n");  // what ../../x.stl would be
    const auto result = run_hostile(r);
    EXPECT_EQ(result.exit_code, 2) << rest;
    EXPECT_EQ(result.output, refused_line(r, "'" + rest +
                                                 "' leads out of package 'hostile' (a package:// path names a file "
                                                 "inside its package)"));
  }
  // Refused before the package is looked for: no package path is needed to say so.
  EXPECT_EQ(error_of([] { resolve_uri("package://p/a/../../b.stl", "/u", PackagePath{}); }),
            "'a/../../b.stl' leads out of package 'p' (a package:// path names a file inside its package)");
}

}  // namespace
}  // namespace trackbench::mesh_guard
