#include "sim/robot_model.h"

#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <console_bridge/console.h>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "core/input_file.h"
#include "sim/mesh_file.h"
#include "sim/metrics.h"
#include "sim/robot_model_finish.h"
#include "sim/urdf_lumping.h"

namespace trackbench {

int RobotModel::find_link(const std::string& link_name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link_name) return static_cast<int>(i);
  return -1;
}

int RobotModel::find_joint(const std::string& joint_name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

double RobotModel::total_mass_kg() const {
  double m = 0.0;
  for (const auto& l : links) m += l.mass_kg;
  return m;
}

namespace {

// urdfdom reports its reasons through console_bridge; keep them so the exception can carry the
// first instead of a bare "failed to parse", and the names they mention can give its line.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ConfigError(where + ": " + what);
}

// "FILE:LINE", or "FILE" when the line is not known.
std::string at_line(const std::string& path, int line) {
  return line > 0 ? path + ":" + std::to_string(line) : path;
}
std::string at_line(const std::string& path, const TiXmlElement* element) {
  return at_line(path, element ? element->Row() : 0);
}

// Where each link and joint of the file is written: urdfdom keeps no line numbers, TinyXML does.
struct UrdfElements {
  const TiXmlElement* robot = nullptr;
  std::map<std::string, const TiXmlElement*> links, joints;

  const TiXmlElement* link(const std::string& name) const {
    const auto it = links.find(name);
    return it == links.end() ? nullptr : it->second;
  }
  const TiXmlElement* joint(const std::string& name) const {
    const auto it = joints.find(name);
    return it == joints.end() ? nullptr : it->second;
  }
};

UrdfElements index_elements(const TiXmlDocument& doc) {
  UrdfElements e;
  e.robot = doc.RootElement();
  if (!e.robot) return e;
  for (auto* l = e.robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
    if (const char* name = l->Attribute("name")) e.links.emplace(name, l);
  for (auto* j = e.robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    if (const char* name = j->Attribute("name")) e.joints.emplace(name, j);
  return e;
}

// The i-th child element called `tag` (urdfdom keeps a link's collisions and visuals in the
// file's order), or null.
const TiXmlElement* nth_child(const TiXmlElement* parent, const char* tag, std::size_t i) {
  const TiXmlElement* e = parent ? parent->FirstChildElement(tag) : nullptr;
  for (; e && i > 0; --i) e = e->NextSiblingElement(tag);
  return e;
}

// An attribute's text as written, "" when absent: messages quote what they found.
std::string attribute_text(const TiXmlElement* e, const char* name) {
  const char* v = e ? e->Attribute(name) : nullptr;
  return v ? v : "";
}

// A number written the way urdfdom reads one (an optional sign, decimal or exponent form,
// nothing after it), or nothing for "abc", "2kg" or "". "nan", "inf" and "1e400" are numbers here
// (not finite), so that the caller can say so.
std::optional<double> number_in(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return std::nullopt;
  const char* begin = text.data() + first;
  const char* end = text.data() + text.find_last_not_of(" \t\r\n") + 1;
  if (*begin == '+') ++begin;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ptr != end || begin == end) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();
  if (ec != std::errc()) return std::nullopt;
  return v;
}

// The whitespace-separated numbers of an attribute (origin xyz="0 0.1 0"), each checked as
// number_in() reads it: "FILE:LINE: WHERE: WHAT 'TEXT' is not a (finite) number".
void check_numbers(const std::string& path, const std::string& where, const TiXmlElement* e, const char* attribute,
                   const std::string& what) {
  if (!e || !e->Attribute(attribute)) return;
  const std::string text = attribute_text(e, attribute);
  std::istringstream words(text);
  for (std::string word; words >> word;) {
    const auto v = number_in(word);
    const std::string quoted = what + " '" + text + "'";
    if (!v) fail(at_line(path, e), where + quoted + " is not a number" + (word == text ? "" : " ('" + word + "')"));
    if (!std::isfinite(*v))
      fail(at_line(path, e), where + quoted + " is not a finite number" + (word == text ? "" : " ('" + word + "')"));
  }
}

// urdfdom reads some numbers of NaN or garbage without a word, and of others drops the element
// they are in (a collision with radius="nan" vanished, and the wheel "had no collision"): every
// number of a link or joint is read here first, to say which attribute holds what.
void check_number_text(const std::string& path, const UrdfElements& elements) {
  const auto origin = [&](const std::string& where, const TiXmlElement* parent) {
    const TiXmlElement* o = parent ? parent->FirstChildElement("origin") : nullptr;
    check_numbers(path, where, o, "xyz", "origin xyz");
    check_numbers(path, where, o, "rpy", "origin rpy");
  };
  if (!elements.robot) return;
  for (auto* link = elements.robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    const std::string where = "link '" + attribute_text(link, "name") + "': ";
    origin(where, link->FirstChildElement("inertial"));
    for (const char* tag : {"collision", "visual"}) {
      std::size_t i = 0;
      for (auto* e = link->FirstChildElement(tag); e; e = e->NextSiblingElement(tag), ++i) {
        const std::string part = where + tag + " " + std::to_string(i) + ": ";
        origin(part, e);
        const TiXmlElement* geometry = e->FirstChildElement("geometry");
        const TiXmlElement* shape = geometry ? geometry->FirstChildElement() : nullptr;
        if (!shape) continue;
        const std::string kind = shape->Value();
        for (const char* attribute : {"size", "radius", "length", "scale"})
          check_numbers(path, part, shape, attribute, kind + " " + attribute);
      }
    }
  }
  for (auto* joint = elements.robot->FirstChildElement("joint"); joint; joint = joint->NextSiblingElement("joint")) {
    const std::string where = "joint '" + attribute_text(joint, "name") + "': ";
    origin(where, joint);
    check_numbers(path, where, joint->FirstChildElement("axis"), "xyz", "axis xyz");
    for (const char* attribute : {"lower", "upper", "effort", "velocity"})
      check_numbers(path, where, joint->FirstChildElement("limit"), attribute, std::string("limit ") + attribute);
  }
}

// urdfdom turns a mass of "abc", "nan" or "inf" into a number without a word (every such file
// said "mass must be > 0, got 0.000000"): the attributes' own text says what is wrong, and where.
void check_inertial_text(const std::string& path, const TiXmlElement* link) {
  const TiXmlElement* inertial = link->FirstChildElement("inertial");
  if (!inertial) return;  // said below, with the link's name
  const std::string where = "link '" + attribute_text(link, "name") + "': ";
  const auto check = [&](const TiXmlElement* e, const char* attribute, const std::string& what) {
    if (!e->Attribute(attribute)) return false;
    const std::string text = attribute_text(e, attribute);
    const auto v = number_in(text);
    if (!v) fail(at_line(path, e), where + what + " value '" + text + "' is not a number");
    if (!std::isfinite(*v)) fail(at_line(path, e), where + what + " value '" + text + "' is not a finite number");
    return *v > 0.0;
  };
  if (const TiXmlElement* mass = inertial->FirstChildElement("mass")) {
    if (!mass->Attribute("value")) fail(at_line(path, mass), where + "<mass> has no value attribute");
    if (!check(mass, "value", "mass"))
      fail(at_line(path, mass), where + "mass must be > 0, got '" + attribute_text(mass, "value") + "'");
  }
  if (const TiXmlElement* inertia = inertial->FirstChildElement("inertia"))
    for (const char* k : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) check(inertia, k, std::string("inertia ") + k);
}

// urdfdom's messages name the element in brackets ("child link [ghost] of joint [j] not found"):
// the first bracketed name that is a joint or a link of the file gives the line, else <robot>'s.
const TiXmlElement* element_named_in(const std::vector<std::string>& messages, const UrdfElements& elements) {
  for (const auto& m : messages) {
    for (auto open = m.find('['); open != std::string::npos; open = m.find('[', open + 1)) {
      const auto close = m.find(']', open);
      if (close == std::string::npos) break;
      const std::string name = m.substr(open + 1, close - open - 1);
      if (const TiXmlElement* j = elements.joint(name)) return j;
      if (const TiXmlElement* l = elements.link(name)) return l;
    }
  }
  return elements.robot;
}

// Reads the mesh files of one model: each file once (a chassis's visual and collision are often
// the same file), and the robot's triangles bounded in all.
struct MeshReader {
  const MeshSource& source;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> by_path;
  std::size_t triangles = 0;

  // "FILE:LINE: link 'NAME' visual 0: mesh 'URI': [RESOLVED: ]what"
  void read(const MeshElement& m, Geometry& out) {
    const std::string& where = m.where;
    const std::string uri = out.mesh_uri;
    const std::string at = m.what + ": mesh '" + uri + "'";
    if (!out.mesh_scale.allFinite() || out.mesh_scale.cwiseAbs().minCoeff() == 0.0)
      fail(where, at + ": scale must be 3 finite non-zero numbers, got '" + m.scale_text + "'");
    try {
      out.mesh_path = source.resolve(uri, m.dir);
    } catch (const ConfigError& e) {
      fail(where, at + ": " + e.what());
    }
    if (const auto it = by_path.find(out.mesh_path); it != by_path.end()) {
      out.mesh = it->second;
      check_reach(where, at, m.scale_text, out);  // each use has its own scale
      return;
    }
    try {
      out.mesh = load_mesh_file(out.mesh_path);
    } catch (const ConfigError& e) {
      const std::string why = e.what();
      // read_input_file's messages start with the path already.
      fail(where, at + ": " + (why.rfind(out.mesh_path + ": ", 0) == 0 ? why : out.mesh_path + ": " + why));
    }
    check_reach(where, at, m.scale_text, out);
    triangles += out.mesh->triangles.size();
    if (triangles > kMaxRobotMeshTriangles)
      fail(where, at + ": the " + source.described_as + "'s meshes hold more than " +
                      std::to_string(kMaxRobotMeshTriangles) + " triangles in all (docs/outputs.md, Limits)");
    by_path.emplace(out.mesh_path, out.mesh);
  }

  // The scaled vertices finite and within kMaxMeshReachM of the mesh's origin along each axis.
  static void check_reach(const std::string& where, const std::string& at, const std::string& scale,
                          const Geometry& g) {
    const std::string scaled = scale.empty() ? "" : " scaled by '" + scale + "',";
    double reach = 0.0;
    for (const auto& v : g.mesh->vertices) {
      const Eigen::Vector3d p = v.cast<double>().cwiseProduct(g.mesh_scale);
      if (!p.allFinite()) fail(where, at + ": " + g.mesh_path + ":" + scaled + " a vertex is not a finite number");
      reach = std::max(reach, p.cwiseAbs().maxCoeff());
    }
    if (reach > kMaxMeshReachM) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", reach);
      fail(where, at + ": " + g.mesh_path + ":" + scaled + " a vertex is " + text +
                      " m from the mesh's origin along an axis, more than " +
                      std::to_string(static_cast<int>(kMaxMeshReachM)) + " m (docs/outputs.md, Limits)");
    }
  }
};

// `shape` is the <box>, <cylinder>, <sphere> or <mesh> element, for the text of its attributes.
// A mesh's file is read by finish_robot_model; `mesh` gets what it needs to.
Geometry to_geometry(const std::string& where, const std::string& what, const urdf::GeometrySharedPtr& g,
                     const TiXmlElement* shape, MeshElement& mesh) {
  if (!g) fail(where, what + ": no geometry");
  Geometry out;
  const auto got = [shape](const char* attribute) { return "'" + attribute_text(shape, attribute) + "'"; };
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.kind = Geometry::Kind::kBox;
      out.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      if (!(out.box_size.minCoeff() > 0.0) || !out.box_size.allFinite())
        fail(where, what + ": box size must be 3 finite numbers > 0, got " + got("size"));
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.kind = Geometry::Kind::kCylinder;
      out.radius_m = c.radius;
      out.length_m = c.length;
      if (!(c.radius > 0.0 && c.length > 0.0) || !std::isfinite(c.radius) || !std::isfinite(c.length))
        fail(where, what + ": cylinder radius and length must be finite and > 0, got radius " + got("radius") +
                        ", length " + got("length"));
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*g);
      out.kind = Geometry::Kind::kSphere;
      out.radius_m = s.radius;
      if (!(s.radius > 0.0) || !std::isfinite(s.radius))
        fail(where, what + ": sphere radius must be finite and > 0, got " + got("radius"));
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      out.kind = Geometry::Kind::kMesh;
      out.mesh_uri = m.filename;
      out.mesh_scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      mesh.where = where;
      mesh.what = what;
      mesh.scale_text = attribute_text(shape, "scale");
      break;
    }
  }
  return out;
}

// The shape element (<box>, <cylinder>, ...) of a link's i-th <collision> or <visual>.
const TiXmlElement* shape_of(const TiXmlElement* link, const char* tag, std::size_t i) {
  const TiXmlElement* e = nth_child(link, tag, i);
  const TiXmlElement* geometry = e ? e->FirstChildElement("geometry") : nullptr;
  return geometry ? geometry->FirstChildElement() : nullptr;
}

}  // namespace

RobotModel load_urdf(const std::string& path, const PackagePath& packages) {
  const std::string xml = read_input_file(path, kMaxUrdfFileBytes, "a URDF file");
  // A xacro file is a macro source, not a URDF: say what to do instead of failing on its macros.
  // (xacro's output keeps the xmlns:xacro attribute: that alone is not a macro.)
  if (std::filesystem::path(path).extension() == ".xacro" || xml.find("<xacro:") != std::string::npos)
    fail(path, "a xacro file, not a URDF: expand it first (`xacro " + std::filesystem::path(path).filename().string() +
                   " > robot.urdf`, ROS's xacro; trackbench does not expand macros) and give robot.urdf the result");

  // TinyXML first: it knows the line of an XML syntax error, which urdfdom does not pass on, and
  // the line of every element, for the messages below.
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    fail(path + ":" + std::to_string(doc.ErrorRow()), std::string("malformed XML: ") + doc.ErrorDesc());
  }
  const UrdfElements elements = index_elements(doc);
  for (auto* l = elements.robot ? elements.robot->FirstChildElement("link") : nullptr; l; l = l->NextSiblingElement("link"))
    check_inertial_text(path, l);
  check_number_text(path, elements);
  const auto link_at = [&](const std::string& name) { return at_line(path, elements.link(name)); };
  const auto joint_at = [&](const std::string& name) { return at_line(path, elements.joint(name)); };
  const auto line_of = [](const TiXmlElement* e) { return e ? e->Row() : 0; };

  CaptureErrors capture;
  console_bridge::useOutputHandler(&capture);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf) {
    fail(at_line(path, element_named_in(capture.errors, elements)),
         "not a valid URDF" + (capture.errors.empty() ? std::string() : ": " + capture.errors.front()));
  }

  RobotModel model;
  model.name = urdf->getName();
  model.source_path = path;
  std::vector<MeshElement> meshes;  // read once the tree is known, by finish_robot_model
  const std::string urdf_dir = std::filesystem::absolute(path).parent_path().string();

  // Depth-first from the root so that every parent precedes its children (btMultiBody needs it).
  // The recursion is bounded: a wheeled robot is two or three links deep, and a chain of thousands
  // of links (a corrupt or hostile file) would overflow the stack.
  std::function<void(const urdf::LinkConstSharedPtr&, int, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                               int parent_joint, int depth) {
    const std::string at = link_at(link->name);
    if (depth > kMaxUrdfDepth)
      fail(at, "link '" + link->name + "': the tree of links is deeper than " + std::to_string(kMaxUrdfDepth) +
                   " (a wheeled robot needs two or three levels)");
    if (model.links.size() >= static_cast<std::size_t>(kMaxUrdfLinks))
      fail(at, "link '" + link->name + "': more than " + std::to_string(kMaxUrdfLinks) + " links");
    const TiXmlElement* element = elements.link(link->name);
    LinkModel lm;
    lm.name = link->name;
    lm.parent_joint = parent_joint;
    lm.source_line = line_of(element);
    const std::string where = "link '" + link->name + "'";
    // No <inertial>: a massless link, as the ROS tools read it; on a fixed joint it is lumped into
    // its parent below (sim/urdf_lumping.h), on a moving one it is refused there.
    if (link->inertial) {
      const auto& in = *link->inertial;
      // Read from the file's text above; this holds for a model urdfdom filled in some other way.
      if (!(in.mass > 0.0) || !std::isfinite(in.mass)) fail(at, where + ": mass must be > 0, got " + std::to_string(in.mass));
      lm.mass_kg = in.mass;
      lm.inertial_origin = to_eigen(in.origin);
      lm.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const TiXmlElement* inertial = element ? element->FirstChildElement("inertial") : nullptr;
      const TiXmlElement* inertia = inertial ? inertial->FirstChildElement("inertia") : nullptr;
      if (!lm.inertia.allFinite() || Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(lm.inertia).eigenvalues().minCoeff() <= 0.0) {
        const auto value = [&](const char* k) { return std::string(k) + "=\"" + attribute_text(inertia, k) + "\""; };
        fail(inertia ? at_line(path, inertia) : at, where + ": inertia must be positive definite, got " + value("ixx") +
                                                        " " + value("ixy") + " " + value("ixz") + " " + value("iyy") + " " +
                                                        value("iyz") + " " + value("izz"));
      }
    }
    const int link_index = static_cast<int>(model.links.size());
    for (size_t i = 0; i < link->collision_array.size(); ++i) {
      const auto& c = link->collision_array[i];
      const TiXmlElement* shape = shape_of(element, "collision", i);
      MeshElement mesh{link_index, false, i, {}, {}, {}, false, urdf_dir};
      lm.collisions.push_back({to_eigen(c->origin), to_geometry(shape ? at_line(path, shape) : at,
                                                                where + " collision " + std::to_string(i), c->geometry, shape, mesh),
                               {}});
      if (lm.collisions.back().geometry.kind == Geometry::Kind::kMesh) meshes.push_back(mesh);
    }
    for (size_t i = 0; i < link->visual_array.size(); ++i) {
      const auto& v = link->visual_array[i];
      const TiXmlElement* shape = shape_of(element, "visual", i);
      // Member by member: `{origin, geometry, {}}` gave rgba an Eigen default, which is uninitialised
      // (a visual without a material got whatever the stack held instead of the default grey).
      VisualElement ve;
      ve.origin = to_eigen(v->origin);
      // Without a <material>, a mesh's own diffuse colour (finish_robot_model).
      MeshElement mesh{link_index, true, i, {}, {}, {}, !v->material, urdf_dir};
      ve.geometry =
          to_geometry(shape ? at_line(path, shape) : at, where + " visual " + std::to_string(i), v->geometry, shape, mesh);
      if (v->material) {
        const auto& c = v->material->color;
        ve.rgba = Eigen::Vector4f(c.r, c.g, c.b, c.a);
      }
      lm.visuals.push_back(ve);
      if (ve.geometry.kind == Geometry::Kind::kMesh) meshes.push_back(mesh);
    }
    model.links.push_back(std::move(lm));

    for (const auto& child : link->child_links) {
      const auto& j = *child->parent_joint;
      const std::string joint_where = joint_at(j.name);
      JointModel jm;
      jm.name = j.name;
      jm.parent_link = link_index;
      jm.source_line = line_of(elements.joint(j.name));
      jm.origin = to_eigen(j.parent_to_joint_origin_transform);
      jm.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
      switch (j.type) {
        case urdf::Joint::FIXED: jm.kind = JointModel::Kind::kFixed; break;
        case urdf::Joint::REVOLUTE: jm.kind = JointModel::Kind::kRevolute; break;
        case urdf::Joint::CONTINUOUS: jm.kind = JointModel::Kind::kContinuous; break;
        case urdf::Joint::PRISMATIC: jm.kind = JointModel::Kind::kPrismatic; break;
        default:
          fail(joint_where, "joint '" + j.name + "': only fixed, revolute, continuous and prismatic joints are supported");
      }
      if (jm.kind != JointModel::Kind::kFixed) {
        if (!(jm.axis.norm() > 0.0) || !jm.axis.allFinite())
          fail(joint_where, "joint '" + j.name + "': axis must be non-zero and finite");
        jm.axis.normalize();
      }
      if (!jm.origin.matrix().allFinite()) fail(joint_where, "joint '" + j.name + "': origin must be finite");
      if (j.limits) {
        jm.lower = j.limits->lower;
        jm.upper = j.limits->upper;
        jm.effort_limit = j.limits->effort;
        jm.velocity_limit = j.limits->velocity;
      }
      const int joint_index = static_cast<int>(model.joints.size());
      model.joints.push_back(jm);
      visit(child, joint_index, depth + 1);
    }
  };
  visit(urdf->getRoot(), -1, 0);
  // Child indices are known only once each child has been visited.
  for (size_t li = 0; li < model.links.size(); ++li)
    if (model.links[li].parent_joint >= 0) model.joints[model.links[li].parent_joint].child_link = static_cast<int>(li);
  return finish_robot_model(std::move(model), meshes,
                            {[&](const std::string& uri, const std::string& dir) { return resolve_uri(uri, dir, packages); },
                             "URDF"});
}

RobotModel finish_robot_model(RobotModel model, const std::vector<MeshElement>& meshes, const MeshSource& source) {
  MeshReader reader{source, {}, 0};
  for (const MeshElement& m : meshes) {
    LinkModel& link = model.links[static_cast<std::size_t>(m.link)];
    if (m.visual) {
      VisualElement& v = link.visuals[m.index];
      reader.read(m, v.geometry);
      if (m.colour_from_file && v.geometry.mesh->diffuse_rgba) v.rgba = *v.geometry.mesh->diffuse_rgba;
    } else {
      reader.read(m, link.collisions[m.index].geometry);
    }
  }
  // Fixed joints and massless links lumped as Gazebo does: wheels on base_link under a massless
  // base_footprint then hang from the root.
  model = lump_fixed_links(model);
  // What can be a wheel (find_wheels' rule) gets a round collision from its mesh.
  for (const JointModel& j : model.joints) {
    if (!is_rotary(j) || j.parent_link != 0) continue;
    if (std::abs(std::abs((j.origin.linear() * j.axis).y()) - 1.0) > 1e-6) continue;
    for (auto& c : model.links[j.child_link].collisions)
      if (c.geometry.kind == Geometry::Kind::kMesh) c = fitted_cylinder(c, j.axis);
  }
  return model;
}

CollisionElement fitted_cylinder(const CollisionElement& mesh_collision, const Eigen::Vector3d& axis) {
  const Geometry& g = mesh_collision.geometry;
  // Columns u, w, a: a right-handed frame whose z is the axis (URDF cylinders lie along z).
  Eigen::Matrix3d frame;
  const Eigen::Vector3d a = axis.normalized();
  frame.col(0) = a.unitOrthogonal();
  frame.col(1) = a.cross(frame.col(0));
  frame.col(2) = a;
  Eigen::AlignedBox3d box;
  for (const auto& v : g.mesh->vertices) {
    const Eigen::Vector3d in_link = mesh_collision.origin * Eigen::Vector3d(v.cast<double>().cwiseProduct(g.mesh_scale));
    box.extend(Eigen::Vector3d(frame.transpose() * in_link));
  }
  CollisionElement out;
  out.fitted_from_mesh = g.mesh_path;
  out.geometry.kind = Geometry::Kind::kCylinder;
  const Eigen::Vector3d size = box.sizes();
  out.geometry.radius_m = std::max(size.x(), size.y()) / 2.0;
  out.geometry.length_m = size.z();
  out.origin.linear() = frame;
  out.origin.translation() = frame * box.center();
  return out;
}

std::vector<int> WheelJoints::driven_joints() const {
  std::vector<int> out{left_joint, right_joint};
  for (const Coupled& c : left_coupled) out.push_back(c.joint);
  for (const Coupled& c : right_coupled) out.push_back(c.joint);
  return out;
}

namespace {

// A driven wheel's joint: its index, the sign of its axis along the root's y, its radius and its
// origin in the root frame. Throws ConfigError for a joint that cannot drive (WheelJoints).
struct WheelJoint {
  int joint = -1;
  double sign = 1.0, radius_m = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};
// `key`: "" for a side's first wheel (its messages name the joint alone), else the coupled key.
WheelJoint wheel_joint(const RobotModel& model, const std::string& name, const char* keys, const std::string& key = "") {
  const std::string& path = model.source_path;
  const int j = model.find_joint(name);
  if (j < 0) fail(path, "no joint named '" + name + "' (" + keys + ")");
  const JointModel& jm = model.joints[j];
  const std::string at = at_line(path, jm.source_line);
  const std::string joint = "joint '" + jm.name + "'" + (key.empty() ? "" : " (" + key + ")");
  if (!is_rotary(jm)) fail(at, joint + ": a wheel joint must be continuous or revolute");
  if (jm.parent_link != 0)
    fail(at, joint + ": a wheel must hang from the root link, directly or through fixed joints; "
                 "its parent '" + model.links[jm.parent_link].name + "' moves on joint '" +
                 model.joints[model.links[jm.parent_link].parent_joint].name + "'");
  const Eigen::Vector3d axis_in_root = jm.origin.linear() * jm.axis;
  if (std::abs(std::abs(axis_in_root.y()) - 1.0) > 1e-6)
    fail(at, joint + ": a wheel axis must be the root's lateral (y) axis");
  const LinkModel& wheel = model.links[jm.child_link];
  WheelJoint w{j, axis_in_root.y() > 0 ? 1.0 : -1.0, round_collision_radius(wheel), jm.origin.translation()};
  if (!(w.radius_m > 0.0))
    fail(at_line(path, wheel.source_line), "link '" + wheel.name + "'" + (key.empty() ? "" : " (" + key + ")") +
                                               ": a wheel needs a cylinder or sphere collision");
  return w;
}

}  // namespace

WheelJoints find_wheels(const RobotModel& model, const std::string& left_joint, const std::string& right_joint,
                        const std::vector<std::string>& left_coupled, const std::vector<std::string>& right_coupled) {
  WheelJoints w;
  const std::string& path = model.source_path;
  const char* keys = "robot.left_wheel_joint / robot.right_wheel_joint";
  const WheelJoint left = wheel_joint(model, left_joint, keys), right = wheel_joint(model, right_joint, keys);
  w.left_joint = left.joint;
  w.right_joint = right.joint;
  if (std::abs(left.radius_m - right.radius_m) > 1e-9)
    fail(at_line(path, model.joints[w.right_joint].source_line),
         "joint '" + right_joint + "': its wheel's radius " + number_to_text(right.radius_m) + " m differs from '" +
             left_joint + "''s " + number_to_text(left.radius_m) + " m");
  if (!(left.centre.y() > right.centre.y()))
    fail(at_line(path, model.joints[w.left_joint].source_line), "joint '" + left_joint + "' is not on the left (+y) of '" + right_joint + "'");
  w.left_sign = left.sign;
  w.right_sign = right.sign;
  w.geometry.wheel_radius_m = left.radius_m;
  w.geometry.half_track_m = (left.centre - right.centre).norm() / 2.0;
  w.axle_midpoint = ((left.centre + right.centre) / 2.0).head<2>();
  if (left_coupled.empty() && right_coupled.empty()) return w;

  // A skid steer: every coupled wheel like its side's first, on its side of the midline.
  const double midline = (left.centre.y() + right.centre.y()) / 2.0;
  std::vector<int> seen{w.left_joint, w.right_joint};
  if (w.left_joint == w.right_joint) fail(path, "joint '" + left_joint + "' is named for both sides");
  Eigen::Vector3d sum = left.centre + right.centre;
  double side_y[2] = {left.centre.y(), right.centre.y()};
  const std::vector<std::string>* lists[2] = {&left_coupled, &right_coupled};
  for (int side = 0; side < 2; ++side) {
    const WheelJoint& first = side == 0 ? left : right;
    const std::string key = side == 0 ? "robot.left_coupled_joints" : "robot.right_coupled_joints";
    for (const std::string& name : *lists[side]) {
      const WheelJoint c = wheel_joint(model, name, key.c_str(), key);
      const std::string at = at_line(path, model.joints[c.joint].source_line);
      if (std::find(seen.begin(), seen.end(), c.joint) != seen.end())
        fail(at, "joint '" + name + "' (" + key + ") is named twice among the driven wheels");
      seen.push_back(c.joint);
      if (std::abs(c.radius_m - first.radius_m) > 1e-9)
        fail(at, "joint '" + name + "' (" + key + "): its wheel's radius " + number_to_text(c.radius_m) +
                     " m differs from '" + model.joints[first.joint].name + "''s " + number_to_text(first.radius_m) +
                     " m: wheels of one side driven together must be alike");
      if (side == 0 ? !(c.centre.y() > midline) : !(c.centre.y() < midline))
        fail(at, "joint '" + name + "' (" + key + ") is not on the " + (side == 0 ? "left (+y)" : "right (-y)") +
                     " side of the robot's midline");
      (side == 0 ? w.left_coupled : w.right_coupled).push_back({c.joint, c.sign});
      sum += c.centre;
      side_y[side] += c.centre.y();
    }
  }
  const double n_left = 1.0 + static_cast<double>(left_coupled.size());
  const double n_right = 1.0 + static_cast<double>(right_coupled.size());
  w.geometry.half_track_m = (side_y[0] / n_left - side_y[1] / n_right) / 2.0;
  w.axle_midpoint = (sum / (n_left + n_right)).head<2>();
  return w;
}

DetectedWheels detect_wheel_joints(const RobotModel& model) {
  std::vector<int> found;
  for (int j = 0; j < static_cast<int>(model.joints.size()); ++j) {
    const JointModel& jm = model.joints[j];
    if (!is_rotary(jm)) continue;
    if (jm.parent_link != 0 || !(round_collision_radius(model.links[jm.child_link]) > 0.0)) continue;
    if (std::abs(std::abs((jm.origin.linear() * jm.axis).y()) - 1.0) > 1e-6) continue;
    found.push_back(j);
  }
  const auto origin = [&](int j) -> Eigen::Vector3d { return model.joints[j].origin.translation(); };
  if (found.size() > 2) {
    // The driven wheels share an axle: the one pair on a common axis (same x and z, opposite
    // sides). A caster wheel on a welded fork is elsewhere.
    std::vector<std::pair<int, int>> pairs;
    for (std::size_t a = 0; a < found.size(); ++a)
      for (std::size_t b = a + 1; b < found.size(); ++b) {
        const Eigen::Vector3d pa = origin(found[a]), pb = origin(found[b]);
        if (std::abs(pa.x() - pb.x()) < 1e-6 && std::abs(pa.z() - pb.z()) < 1e-6 && pa.y() * pb.y() < 0.0)
          pairs.emplace_back(found[a], found[b]);
      }
    // Only when no other candidate is on that axle too (a third wheel there is a question).
    bool alone = pairs.size() == 1;
    for (int j : found)
      if (alone && j != pairs[0].first && j != pairs[0].second) {
        const Eigen::Vector3d pj = origin(j), pa = origin(pairs[0].first);
        alone = !(std::abs(pj.x() - pa.x()) < 1e-6 && std::abs(pj.z() - pa.z()) < 1e-6);
      }
    if (alone) {
      found = {pairs[0].first, pairs[0].second};
    } else if (found.size() == 4 || found.size() == 6) {
      // A skid steer: as many wheels on each side of the wheels' mean y, all of one radius.
      double mean_y = 0.0;
      for (int j : found) mean_y += origin(j).y() / static_cast<double>(found.size());
      std::vector<int> sides[2];
      bool alike = true;
      const double r0 = round_collision_radius(model.links[model.joints[found[0]].child_link]);
      for (int j : found) {
        sides[origin(j).y() > mean_y ? 0 : 1].push_back(j);
        alike = alike && std::abs(round_collision_radius(model.links[model.joints[j].child_link]) - r0) <= 1e-9;
      }
      if (alike && sides[0].size() == sides[1].size()) {
        DetectedWheels d;
        for (auto& side : sides)  // front to back; the front wheel is the side's own
          std::stable_sort(side.begin(), side.end(), [&](int a, int b) { return origin(a).x() > origin(b).x(); });
        d.left = model.joints[sides[0][0]].name;
        d.right = model.joints[sides[1][0]].name;
        for (std::size_t i = 1; i < sides[0].size(); ++i) {
          d.left_coupled.push_back(model.joints[sides[0][i]].name);
          d.right_coupled.push_back(model.joints[sides[1][i]].name);
        }
        return d;
      }
    }
  }
  std::string names;
  for (int j : found) names += (names.empty() ? "" : ", ") + ("'" + model.joints[j].name + "'");
  const std::string what = " (a wheel: a continuous or revolute joint from the root link about its y axis, to a link "
                           "with a cylinder or sphere collision); name them with robot.left_wheel_joint and "
                           "robot.right_wheel_joint (and a skid steer's others with robot.left_coupled_joints and "
                           "robot.right_coupled_joints)";
  if (found.size() != 2)
    fail(model.source_path, "cannot tell the wheels: " +
                                (found.empty() ? std::string("no joint looks like one")
                                               : std::to_string(found.size()) + " joints look like one: " + names) +
                                what);
  const JointModel& a = model.joints[found[0]];
  const JointModel& b = model.joints[found[1]];
  const double ya = a.origin.translation().y(), yb = b.origin.translation().y();
  if (!(std::abs(ya - yb) > 1e-9))
    fail(model.source_path, "cannot tell the wheels: " + names + " are not on opposite sides" + what);
  return ya > yb ? DetectedWheels{a.name, b.name, {}, {}} : DetectedWheels{b.name, a.name, {}, {}};
}

Eigen::Isometry3d link_at_rest(const RobotModel& model, int link) {
  Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
  for (int l = link; model.links[l].parent_joint >= 0; l = model.joints[model.links[l].parent_joint].parent_link)
    tf = model.joints[model.links[l].parent_joint].origin * tf;
  return tf;
}

namespace {

// A joint's axis in the root frame with every joint at zero.
Eigen::Vector3d axis_in_root(const RobotModel& model, const JointModel& joint) {
  return (link_at_rest(model, joint.parent_link).linear() * joint.origin.linear() * joint.axis).normalized();
}

bool has_sphere(const LinkModel& link) {
  for (const auto& c : link.collisions)
    if (c.geometry.kind == Geometry::Kind::kSphere) return true;
  return false;
}

// The swivel joint above `link` when `link` is a swivel caster's wheel, else -1: a round wheel on
// a rotary joint about a horizontal axis, from a link on a rotary joint about the vertical axis.
int swivel_joint_of(const RobotModel& model, int link) {
  const int wheel_joint = model.links[link].parent_joint;
  if (wheel_joint < 0 || !(round_collision_radius(model.links[link]) > 0.0)) return -1;
  const JointModel& wj = model.joints[wheel_joint];
  if (!is_rotary(wj) || std::abs(axis_in_root(model, wj).z()) > 1e-6) return -1;
  const int swivel = model.links[wj.parent_link].parent_joint;
  if (swivel < 0 || !is_rotary(model.joints[swivel])) return -1;
  if (std::abs(std::abs(axis_in_root(model, model.joints[swivel]).z()) - 1.0) > 1e-6) return -1;
  return swivel;
}

// A round link on a rotary joint rolls (a caster wheel on a welded fork): a wheel's friction.
bool rolls(const RobotModel& model, int link) {
  const int j = model.links[link].parent_joint;
  return j >= 0 && is_rotary(model.joints[j]) && round_collision_radius(model.links[link]) > 0.0;
}

bool is_wheel_link(const WheelJoints& wheels, const RobotModel& model, int link) {
  for (int j : wheels.driven_joints())
    if (link == model.joints[j].child_link) return true;
  return false;
}

}  // namespace

std::vector<Caster> detect_casters(const RobotModel& model, const WheelJoints& wheels) {
  std::vector<Caster> found;
  for (int i = 1; i < static_cast<int>(model.links.size()); ++i)
    if (!is_wheel_link(wheels, model, i))
      if (const int swivel = swivel_joint_of(model, i); swivel >= 0) found.push_back({Caster::Kind::kSwivel, i, swivel});
  for (int i = 1; i < static_cast<int>(model.links.size()); ++i)
    if (!is_wheel_link(wheels, model, i) && swivel_joint_of(model, i) < 0 && has_sphere(model.links[i]))
      found.push_back({Caster::Kind::kBall, i, -1});
  const double ground = ground_height_at_rest(model);
  for (int i = 1; i < static_cast<int>(model.links.size()); ++i) {
    if (is_wheel_link(wheels, model, i) || swivel_joint_of(model, i) >= 0 || has_sphere(model.links[i])) continue;
    for (const auto& c : model.links[i].collisions)
      if (lowest_point_z(model, i, c) <= ground + kTouchesGround_m) {
        found.push_back({rolls(model, i) ? Caster::Kind::kSwivel : Caster::Kind::kSlide, i, -1});
        break;
      }
  }
  if (found.size() > 2) {
    std::string names;
    for (const auto& c : found) names += (names.empty() ? "'" : ", '") + model.links[c.link].name + "'";
    fail(model.source_path, "cannot tell the casters: " + std::to_string(found.size()) +
                                " links look like one (a sphere collision, or a wheel on a vertical swivel): " +
                                names + "; name them with robot.caster_links ([] for none)");
  }
  return found;
}

Caster caster_named(const RobotModel& model, const WheelJoints& wheels, const std::string& link_name) {
  const int link = model.find_link(link_name);
  if (link < 0) {
    for (const LumpedLink& l : model.lumped)
      if (l.link == link_name)
        fail(model.source_path, "link '" + link_name + "' is part of '" + l.into + "' (lumped by its fixed joint '" +
                                    l.joint + "'" + (l.massless ? ", it has no <inertial>" : "") +
                                    "): a caster must be a link of its own, with a mass, a collision, and a parent with a mass");
    fail(model.source_path, "no link named '" + link_name + "'");
  }
  const std::string at = at_line(model.source_path, model.links[link].source_line);
  if (link == 0) fail(at, "link '" + link_name + "' is the root, not a caster");
  if (is_wheel_link(wheels, model, link)) fail(at, "link '" + link_name + "' is a driven wheel, not a caster");
  if (model.links[link].collisions.empty()) fail(at, "link '" + link_name + "' has no collision to touch the ground");
  const int swivel = swivel_joint_of(model, link);
  if (swivel >= 0) return Caster{Caster::Kind::kSwivel, link, swivel};
  if (has_sphere(model.links[link])) return Caster{Caster::Kind::kBall, link, -1};
  return Caster{rolls(model, link) ? Caster::Kind::kSwivel : Caster::Kind::kSlide, link, -1};
}

double round_collision_radius(const LinkModel& link) {
  double r = 0.0;
  for (const auto& c : link.collisions)
    if (c.geometry.kind == Geometry::Kind::kCylinder || c.geometry.kind == Geometry::Kind::kSphere)
      r = std::max(r, c.geometry.radius_m);
  return r;
}

RobotModel changed_robot(const RobotModel& model, const WheelJoints& wheels, const PlantGeometryChange& change) {
  RobotModel out = model;
  const auto scale_wheel = [&out](int joint, double scale) {
    if (scale == 1.0) return;
    JointModel& j = out.joints[joint];
    LinkModel& wheel = out.links[j.child_link];
    const double r = round_collision_radius(wheel);
    for (auto& c : wheel.collisions)
      if (c.geometry.kind == Geometry::Kind::kCylinder || c.geometry.kind == Geometry::Kind::kSphere)
        c.geometry.radius_m *= scale;
    for (auto& v : wheel.visuals)
      if (v.geometry.kind == Geometry::Kind::kCylinder || v.geometry.kind == Geometry::Kind::kSphere)
        v.geometry.radius_m *= scale;
    // Raised by what the radius gained: the wheel's bottom stays where it was under the chassis.
    j.origin.translation().z() += r * scale - r;
  };
  scale_wheel(wheels.left_joint, change.left_radius_scale);
  scale_wheel(wheels.right_joint, change.right_radius_scale);
  for (const auto& c : wheels.left_coupled) scale_wheel(c.joint, change.left_radius_scale);
  for (const auto& c : wheels.right_coupled) scale_wheel(c.joint, change.right_radius_scale);
  if (change.track_scale != 1.0) {
    // About the midline of the first pair, every driven wheel (a skid steer's coupled ones too).
    const double mid = (out.joints[wheels.left_joint].origin.translation().y() +
                        out.joints[wheels.right_joint].origin.translation().y()) / 2.0;
    for (int j : wheels.driven_joints()) {
      double& y = out.joints[j].origin.translation().y();
      y = mid + change.track_scale * (y - mid);
    }
  }
  if (change.payload_kg > 0.0) {
    LinkModel& base = out.links[0];
    const double m0 = base.mass_kg, mp = change.payload_kg, m = m0 + mp;
    const Eigen::Vector3d c0 = base.inertial_origin.translation();
    const Eigen::Vector3d c = (m0 * c0 + mp * change.payload_at) / m;
    // Parallel axis: I_c = R I0 R^T + m0 (|d0|^2 E - d0 d0^T) + mp (|dp|^2 E - dp dp^T).
    const auto shift = [](double mass, const Eigen::Vector3d& d) {
      return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
    };
    const Eigen::Matrix3d R = base.inertial_origin.linear();
    base.inertia = R * base.inertia * R.transpose() + shift(m0, c0 - c) + shift(mp, change.payload_at - c);
    base.inertia = (0.5 * (base.inertia + base.inertia.transpose())).eval();
    base.inertial_origin = Eigen::Isometry3d::Identity();
    base.inertial_origin.translation() = c;
    base.mass_kg = m;
  }
  return out;
}

}  // namespace trackbench
