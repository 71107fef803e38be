#include "sim/sdf_model.h"

#include <sdf/Box.hh>
#include <sdf/Collision.hh>
#include <sdf/Console.hh>
#include <sdf/Cylinder.hh>
#include <sdf/Element.hh>
#include <sdf/Error.hh>
#include <sdf/Geometry.hh>
#include <sdf/Joint.hh>
#include <sdf/JointAxis.hh>
#include <sdf/Link.hh>
#include <sdf/Material.hh>
#include <sdf/Mesh.hh>
#include <sdf/Model.hh>
#include <sdf/ParserConfig.hh>
#include <sdf/Root.hh>
#include <sdf/SemanticPose.hh>
#include <sdf/Sphere.hh>
#include <sdf/Visual.hh>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "core/error.h"
#include "core/input_file.h"
#include "sim/robot_model_finish.h"

namespace trackbench {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void sdf_fail(const std::string& where, const std::string& what) {
  throw ConfigError(where + ": " + what);
}

// The file an element was read from: `path` as the user gave it, or the file an <include> brought
// it from.
std::string sdf_file(const std::string& path, const sdf::ElementPtr& e) {
  if (!e || e->FilePath().empty()) return path;
  const auto normal = [](const std::string& p) { return fs::absolute(p).lexically_normal(); };
  return normal(e->FilePath()) == normal(path) ? path : e->FilePath();
}

// "FILE:LINE" of an element (sdformat keeps the file and line of every element it read), or "FILE".
std::string sdf_at(const std::string& path, const sdf::ElementPtr& e) {
  const int line = e ? e->LineNumber().value_or(0) : 0;
  const std::string file = sdf_file(path, e);
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

int sdf_line(const sdf::ElementPtr& e) { return e ? e->LineNumber().value_or(0) : 0; }

// The value of a child element as sdformat read it ("" when absent): messages quote it.
std::string value_text(const sdf::ElementPtr& e, const std::string& child) {
  if (!e || !e->HasElement(child)) return "";
  const sdf::ElementPtr c = e->GetElement(child);
  return c->GetValue() ? c->GetValue()->GetAsString() : "";
}

Eigen::Isometry3d from_sdf(const ignition::math::Pose3d& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.Pos().X(), p.Pos().Y(), p.Pos().Z());
  t.linear() = Eigen::Quaterniond(p.Rot().W(), p.Rot().X(), p.Rot().Y(), p.Rot().Z())
                   .normalized()
                   .toRotationMatrix();
  return t;
}

Eigen::Vector3d from_sdf(const ignition::math::Vector3d& v) { return Eigen::Vector3d(v.X(), v.Y(), v.Z()); }

// sdformat's messages may run over several lines: the first says what is wrong.
std::string first_line(std::string text) {
  text.erase(0, text.find_first_not_of(" \t\r\n"));
  text = text.substr(0, text.find('\n'));
  text.erase(text.find_last_not_of(" \t\r\n") + 1);
  return text;
}

void add_model_dirs(PackagePath& out, const char* list, const std::string& from) {
  if (!list) return;
  std::stringstream ss(list);
  for (std::string dir; std::getline(ss, dir, ':');)
    if (!dir.empty()) out.entries.push_back({fs::absolute(dir).lexically_normal().string(), from});
}

// sdformat prints its warnings to std::cerr through one process-wide console; a load keeps them
// out of trackbench's stderr (one line per refusal) and holds the console alone while it does.
class QuietSdformat {
 public:
  QuietSdformat() : lock_(mutex()), before_(sdf::Console::Instance()->GetMsgStream().GetStream()) {
    sdf::Console::Instance()->GetMsgStream().SetStream(&said_);
  }
  ~QuietSdformat() { sdf::Console::Instance()->GetMsgStream().SetStream(before_); }
  QuietSdformat(const QuietSdformat&) = delete;
  QuietSdformat& operator=(const QuietSdformat&) = delete;
  std::string said() const { return said_.str(); }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::ostream* before_;
  std::ostringstream said_;
};

std::string joint_type_name(sdf::JointType t) {
  switch (t) {
    case sdf::JointType::BALL: return "ball";
    case sdf::JointType::CONTINUOUS: return "continuous";
    case sdf::JointType::FIXED: return "fixed";
    case sdf::JointType::GEARBOX: return "gearbox";
    case sdf::JointType::PRISMATIC: return "prismatic";
    case sdf::JointType::REVOLUTE: return "revolute";
    case sdf::JointType::REVOLUTE2: return "revolute2";
    case sdf::JointType::SCREW: return "screw";
    case sdf::JointType::UNIVERSAL: return "universal";
    case sdf::JointType::INVALID: break;
  }
  return "invalid";
}

std::string geometry_type_name(sdf::GeometryType t) {
  switch (t) {
    case sdf::GeometryType::EMPTY: return "empty";
    case sdf::GeometryType::BOX: return "box";
    case sdf::GeometryType::CYLINDER: return "cylinder";
    case sdf::GeometryType::PLANE: return "plane";
    case sdf::GeometryType::SPHERE: return "sphere";
    case sdf::GeometryType::MESH: return "mesh";
    case sdf::GeometryType::HEIGHTMAP: return "heightmap";
    case sdf::GeometryType::CAPSULE: return "capsule";
    case sdf::GeometryType::ELLIPSOID: return "ellipsoid";
  }
  return "unknown";
}

// An SDF limit that is not enforced (negative, SDF's -1 default, or infinite) is "not given" (0),
// as a URDF without that attribute.
double enforced_limit(double v) { return std::isfinite(v) && v > 0.0 ? v : 0.0; }

// One SDF file's model read into a RobotModel: holds what every step needs.
class SdfReader {
 public:
  SdfReader(const std::string& path, const sdf::Model& model)
      : path_(path), model_(model), name_("model '" + model.Name() + "'") {}

  [[noreturn]] void refuse(const sdf::ElementPtr& at, const std::string& what) const {
    sdf_fail(sdf_at(path_, at ? at : model_.Element()), name_ + what);
  }

  RobotModel read(const MeshSource& meshes_from) {
    check_model();
    const std::vector<const sdf::Link*> order = tree_order();
    RobotModel model;
    model.name = model_.Name();
    model.source_path = path_;
    std::map<std::string, int> index;  // link name -> index in `order`
    for (std::size_t i = 0; i < order.size(); ++i) index[order[i]->Name()] = static_cast<int>(i);
    for (std::size_t i = 0; i < order.size(); ++i) {
      const sdf::Link& link = *order[i];
      const sdf::Joint* joint = parent_joint_.count(link.Name()) ? parent_joint_.at(link.Name()) : nullptr;
      LinkModel lm = read_link(link, joint, static_cast<int>(i));
      if (joint) {
        const int parent = index.at(parent_of_.at(link.Name()));
        lm.parent_joint = static_cast<int>(model.joints.size());
        JointModel jm = read_joint(*joint, *order[static_cast<std::size_t>(parent)], parent);
        jm.child_link = static_cast<int>(i);
        model.joints.push_back(jm);
      }
      model.links.push_back(std::move(lm));
    }
    return finish_robot_model(std::move(model), meshes_, meshes_from);
  }

 private:
  void check_model() {
    if (model_.Static())
      refuse(model_.Element(), ": a static model (<static>true</static>) stands still: a robot must be able to move");
    if (model_.ModelCount() > 0) {
      const sdf::Model* nested = model_.ModelByIndex(0);
      // Said at the <include> that brought it, when one did: that is where to add merge="true".
      const sdf::ElementPtr include = nested->Element() ? nested->Element()->GetIncludeElement() : nullptr;
      refuse(include ? include : nested->Element(), ": nested model '" + nested->Name() +
                                    "': trackbench reads one model of links and joints (give robot.urdf the "
                                    "nested model's own model.sdf, or merge it with <include merge=\"true\">)");
    }
    if (model_.InterfaceModelCount() > 0)
      refuse(model_.Element(), ": a nested model from a custom parser: trackbench reads one model of links and joints");
    if (model_.LinkCount() == 0) refuse(model_.Element(), ": no <link>");
    if (model_.LinkCount() > static_cast<std::uint64_t>(kMaxUrdfLinks))
      refuse(model_.Element(), ": more than " + std::to_string(kMaxUrdfLinks) + " links");
  }

  // The links from the root, depth first, each link's children in the order of their joints'
  // names (urdfdom's order: it keeps joints in a std::map). Refuses what is not one tree.
  std::vector<const sdf::Link*> tree_order() {
    std::map<std::string, std::vector<const sdf::Joint*>> children;  // parent link -> joints
    for (std::uint64_t j = 0; j < model_.JointCount(); ++j) {
      const sdf::Joint& joint = *model_.JointByIndex(j);
      const std::string what = " joint '" + joint.Name() + "'";
      switch (joint.Type()) {
        case sdf::JointType::FIXED:
        case sdf::JointType::REVOLUTE:
        case sdf::JointType::CONTINUOUS:
        case sdf::JointType::PRISMATIC:
          break;
        default:
          refuse(joint.Element(), what + ": a " + joint_type_name(joint.Type()) +
                                      " joint; only fixed, revolute, continuous and prismatic joints are supported");
      }
      std::string parent, child;
      if (joint.ParentLinkName() == "world" || !joint.ResolveParentLink(parent).empty() || parent == "world")
        refuse(joint.Element(), what + ": its parent is the world: a robot that drives cannot be fixed to it");
      if (!joint.ResolveChildLink(child).empty() || !model_.LinkNameExists(child))
        refuse(joint.Element(), what + ": its child '" + joint.ChildLinkName() + "' is no link of the model");
      if (!model_.LinkNameExists(parent))
        refuse(joint.Element(), what + ": its parent '" + joint.ParentLinkName() + "' is no link of the model");
      if (const auto it = parent_joint_.find(child); it != parent_joint_.end())
        refuse(joint.Element(), what + ": link '" + child + "' is the child of joint '" + it->second->Name() +
                                    "' already: the links must form a tree (no closed loops)");
      parent_joint_[child] = &joint;
      parent_of_[child] = parent;
      children[parent].push_back(&joint);
    }
    for (auto& [parent, joints] : children)
      std::sort(joints.begin(), joints.end(), [](const sdf::Joint* a, const sdf::Joint* b) { return a->Name() < b->Name(); });
    std::vector<const sdf::Link*> roots;
    for (std::uint64_t l = 0; l < model_.LinkCount(); ++l)
      if (!parent_joint_.count(model_.LinkByIndex(l)->Name())) roots.push_back(model_.LinkByIndex(l));
    if (roots.empty()) refuse(model_.Element(), ": every link is the child of a joint: the joints form a closed loop");
    if (roots.size() > 1)
      refuse(roots[1]->Element(), ": links '" + roots[0]->Name() + "' and '" + roots[1]->Name() +
                                      "' hang from no joint: the links must form one tree (a link without a joint "
                                      "moves on its own in SDF)");
    std::vector<const sdf::Link*> order;
    // Depth first, with an explicit stack; the depth is bounded as load_urdf's is.
    std::vector<std::pair<const sdf::Link*, int>> stack{{roots[0], 0}};
    while (!stack.empty()) {
      const auto [link, depth] = stack.back();
      stack.pop_back();
      if (depth > kMaxUrdfDepth)
        refuse(link->Element(), " link '" + link->Name() + "': the tree of links is deeper than " +
                                    std::to_string(kMaxUrdfDepth) + " (a wheeled robot needs two or three levels)");
      order.push_back(link);
      const auto it = children.find(link->Name());
      if (it == children.end()) continue;
      for (auto j = it->second.rbegin(); j != it->second.rend(); ++j) {
        std::string child;
        (*j)->ResolveChildLink(child);
        stack.emplace_back(model_.LinkByName(child), depth + 1);
      }
    }
    if (order.size() != model_.LinkCount()) {
      // A link with a parent joint that the root does not reach: in a loop of its own.
      for (std::uint64_t l = 0; l < model_.LinkCount(); ++l)
        if (std::find(order.begin(), order.end(), model_.LinkByIndex(l)) == order.end())
          refuse(model_.LinkByIndex(l)->Element(), " link '" + model_.LinkByIndex(l)->Name() +
                                                       "': its joints form a closed loop that the root link '" +
                                                       roots[0]->Name() + "' does not reach");
    }
    return order;
  }

  // The frame a link's contents are expressed in (URDF's link frame): the root link's own frame,
  // else its parent joint's frame, which URDF makes the child link's.
  static std::string body_frame(const sdf::Link& link, const sdf::Joint* joint) {
    return joint ? joint->Name() : link.Name();
  }

  // The pose `p` (with raw pose and relative_to) resolved in the frame `to` through sdformat's
  // graph.
  Eigen::Isometry3d resolve(const sdf::SemanticPose& p, const std::string& to, const sdf::ElementPtr& at,
                            const std::string& what) const {
    ignition::math::Pose3d pose;
    const sdf::Errors errors = p.Resolve(pose, to);
    if (!errors.empty()) refuse(at, what + ": its pose cannot be resolved: " + first_line(errors.front().Message()));
    const Eigen::Isometry3d out = from_sdf(pose);
    if (!out.matrix().allFinite()) refuse(at, what + ": its pose must be finite");
    return out;
  }

  // The link frame in its body frame: identity for the root, the inverse of the joint's pose in the
  // link for the others.
  Eigen::Isometry3d link_in_body(const sdf::Link& link, const sdf::Joint* joint) const {
    if (!joint) return Eigen::Isometry3d::Identity();
    const std::string what = " joint '" + joint->Name() + "'";
    return resolve(joint->SemanticPose(), link.Name(), joint->Element(), what).inverse();
  }

  // A collision's or visual's pose in the body frame.
  template <typename Part>
  Eigen::Isometry3d part_in_body(const Part& part, const sdf::Link& link, const sdf::Joint* joint,
                                 const std::string& what) const {
    return resolve(part.SemanticPose(), body_frame(link, joint), part.Element(), what);
  }

  Geometry read_geometry(const sdf::Geometry* g, const std::string& what, MeshElement& mesh) const {
    Geometry out;
    if (!g) refuse(nullptr, what + ": no <geometry>");
    switch (g->Type()) {
      case sdf::GeometryType::BOX: {
        out.kind = Geometry::Kind::kBox;
        out.box_size = from_sdf(g->BoxShape()->Size());
        if (!(out.box_size.minCoeff() > 0.0) || !out.box_size.allFinite())
          refuse(g->BoxShape()->Element(), what + ": box size must be 3 finite numbers > 0, got '" +
                                               value_text(g->BoxShape()->Element(), "size") + "'");
        break;
      }
      case sdf::GeometryType::CYLINDER: {
        const sdf::Cylinder& c = *g->CylinderShape();
        out.kind = Geometry::Kind::kCylinder;
        out.radius_m = c.Radius();
        out.length_m = c.Length();
        if (!(c.Radius() > 0.0 && c.Length() > 0.0) || !std::isfinite(c.Radius()) || !std::isfinite(c.Length()))
          refuse(c.Element(), what + ": cylinder radius and length must be finite and > 0, got radius '" +
                                  value_text(c.Element(), "radius") + "', length '" + value_text(c.Element(), "length") + "'");
        break;
      }
      case sdf::GeometryType::SPHERE: {
        const sdf::Sphere& s = *g->SphereShape();
        out.kind = Geometry::Kind::kSphere;
        out.radius_m = s.Radius();
        if (!(s.Radius() > 0.0) || !std::isfinite(s.Radius()))
          refuse(s.Element(), what + ": sphere radius must be finite and > 0, got '" + value_text(s.Element(), "radius") + "'");
        break;
      }
      case sdf::GeometryType::MESH: {
        const sdf::Mesh& m = *g->MeshShape();
        if (!m.Submesh().empty())
          refuse(m.Element(), what + ": mesh '" + m.Uri() + "': <submesh> '" + m.Submesh() +
                                  "' is not supported (trackbench reads the whole file)");
        out.kind = Geometry::Kind::kMesh;
        out.mesh_uri = m.Uri();
        out.mesh_scale = from_sdf(m.Scale());
        mesh.where = sdf_at(path_, m.Element());
        mesh.what = name_ + what;
        mesh.scale_text = value_text(m.Element(), "scale");
        // A relative URI of a model brought in by <include> is relative to that model's file.
        mesh.dir = fs::absolute(sdf_file(path_, m.Element())).parent_path().lexically_normal().string();
        break;
      }
      default:
        refuse(g->Element(), what + ": a " + geometry_type_name(g->Type()) +
                                 " geometry; only box, cylinder, sphere and mesh are supported");
    }
    return out;
  }

  LinkModel read_link(const sdf::Link& link, const sdf::Joint* joint, int link_index) {
    LinkModel lm;
    lm.name = link.Name();
    lm.source_line = sdf_line(link.Element());
    const std::string where = " link '" + link.Name() + "'";
    const Eigen::Isometry3d link_in_body_frame = link_in_body(link, joint);
    // No <inertial>: massless, as a URDF's link (sdformat gives such a link 1 kg); lumped into its
    // parent when on a fixed joint, refused on a moving one (sim/urdf_lumping.h).
    if (link.Element() && link.Element()->HasElement("inertial")) {
      const auto& in = link.Inertial();
      const auto& mm = in.MassMatrix();
      lm.mass_kg = mm.Mass();
      lm.inertial_origin = link_in_body_frame * from_sdf(in.Pose());
      lm.inertia << mm.Ixx(), mm.Ixy(), mm.Ixz(), mm.Ixy(), mm.Iyy(), mm.Iyz(), mm.Ixz(), mm.Iyz(), mm.Izz();
      const sdf::ElementPtr inertial = link.Element()->GetElement("inertial");
      const sdf::ElementPtr inertia = inertial->HasElement("inertia") ? inertial->GetElement("inertia") : inertial;
      if (!lm.inertia.allFinite() || !lm.inertial_origin.matrix().allFinite() ||
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(lm.inertia).eigenvalues().minCoeff() <= 0.0) {
        std::string got;
        for (const char* k : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"})
          got += std::string(got.empty() ? "" : " ") + k + "=" + value_text(inertia, k);
        refuse(inertia, where + ": inertia must be positive definite, got " + got);
      }
    }
    for (std::uint64_t i = 0; i < link.CollisionCount(); ++i) {
      const sdf::Collision& c = *link.CollisionByIndex(i);
      const std::string what = where + " collision '" + c.Name() + "'";
      MeshElement mesh{link_index, false, static_cast<std::size_t>(i), {}, {}, {}, false, {}};
      CollisionElement ce;
      ce.origin = part_in_body(c, link, joint, what);
      ce.geometry = read_geometry(c.Geom(), what, mesh);
      lm.collisions.push_back(ce);
      if (ce.geometry.kind == Geometry::Kind::kMesh) meshes_.push_back(mesh);
    }
    for (std::uint64_t i = 0; i < link.VisualCount(); ++i) {
      const sdf::Visual& v = *link.VisualByIndex(i);
      const std::string what = where + " visual '" + v.Name() + "'";
      // A <material> with a <diffuse> colour gives it; Gazebo classic's <script> materials are
      // names trackbench cannot look up: then the mesh file's colour, else the default grey.
      const bool diffuse = v.Material() && v.Material()->Element() && v.Material()->Element()->HasElement("diffuse");
      MeshElement mesh{link_index, true, static_cast<std::size_t>(i), {}, {}, {}, !diffuse, {}};
      VisualElement ve;
      ve.origin = part_in_body(v, link, joint, what);
      ve.geometry = read_geometry(v.Geom(), what, mesh);
      if (diffuse) {
        const auto c = v.Material()->Diffuse();
        ve.rgba = Eigen::Vector4f(c.R(), c.G(), c.B(), c.A());
      }
      lm.visuals.push_back(ve);
      if (ve.geometry.kind == Geometry::Kind::kMesh) meshes_.push_back(mesh);
    }
    return lm;
  }

  JointModel read_joint(const sdf::Joint& joint, const sdf::Link& parent, int parent_index) const {
    JointModel jm;
    jm.name = joint.Name();
    jm.parent_link = parent_index;
    jm.source_line = sdf_line(joint.Element());
    const std::string what = " joint '" + joint.Name() + "'";
    const sdf::Joint* grandparent_joint = parent_joint_.count(parent.Name()) ? parent_joint_.at(parent.Name()) : nullptr;
    jm.origin = resolve(joint.SemanticPose(), body_frame(parent, grandparent_joint), joint.Element(), what);
    switch (joint.Type()) {
      case sdf::JointType::FIXED: jm.kind = JointModel::Kind::kFixed; break;
      case sdf::JointType::CONTINUOUS: jm.kind = JointModel::Kind::kContinuous; break;
      case sdf::JointType::PRISMATIC: jm.kind = JointModel::Kind::kPrismatic; break;
      default: jm.kind = JointModel::Kind::kRevolute; break;
    }
    if (jm.kind == JointModel::Kind::kFixed) {
      jm.axis = Eigen::Vector3d::Zero();  // as urdfdom leaves a fixed joint's
      return jm;
    }
    const sdf::JointAxis* axis = joint.Axis(0);
    if (!axis) refuse(joint.Element(), what + ": no <axis>");
    ignition::math::Vector3d xyz = axis->Xyz();
    const sdf::Errors errors = axis->ResolveXyz(xyz);  // in the joint frame: the child's body frame
    if (!errors.empty())
      refuse(axis->Element(), what + ": its axis cannot be resolved: " + first_line(errors.front().Message()));
    jm.axis = from_sdf(xyz);
    if (!(jm.axis.norm() > 0.0) || !jm.axis.allFinite()) refuse(axis->Element(), what + ": axis must be non-zero and finite");
    jm.axis.normalize();
    jm.effort_limit = enforced_limit(axis->Effort());
    jm.velocity_limit = enforced_limit(axis->MaxVelocity());
    if (jm.kind == JointModel::Kind::kRevolute || jm.kind == JointModel::Kind::kPrismatic) {
      jm.lower = axis->Lower();
      jm.upper = axis->Upper();
      // SDF's defaults (+-1e16) or infinite limits: a revolute joint that turns freely.
      const bool unlimited = !(std::isfinite(jm.lower) && std::isfinite(jm.upper)) || (jm.lower <= -1e16 && jm.upper >= 1e16);
      if (unlimited && jm.kind == JointModel::Kind::kRevolute) {
        jm.kind = JointModel::Kind::kContinuous;
        jm.lower = jm.upper = 0.0;
      }
    }
    return jm;
  }

  std::string path_;
  const sdf::Model& model_;
  std::string name_;  // "model 'NAME'", the start of every message
  std::map<std::string, const sdf::Joint*> parent_joint_;  // child link -> its joint
  std::map<std::string, std::string> parent_of_;           // child link -> parent link
  std::vector<MeshElement> meshes_;
};

// The first element named `name` below `e` in the file's order, or null.
sdf::ElementPtr first_child(const sdf::ElementPtr& e, const std::string& name) {
  return e && e->HasElement(name) ? e->GetElement(name) : nullptr;
}

// The text of the file's first element name, "" when there is none before the end.
std::string root_element_name(const std::string& xml) {
  std::size_t at = 0;
  if (xml.compare(0, 3, "\xEF\xBB\xBF") == 0) at = 3;  // UTF-8 byte order mark
  while (true) {
    at = xml.find('<', at);
    if (at == std::string::npos) return "";
    if (xml.compare(at, 4, "<!--") == 0) {
      at = xml.find("-->", at);
      if (at == std::string::npos) return "";
    } else if (xml.compare(at, 2, "<?") == 0 || xml.compare(at, 2, "<!") == 0) {
      at = xml.find('>', at);
      if (at == std::string::npos) return "";
    } else {
      const std::size_t begin = at + 1;
      const std::size_t end = xml.find_first_of(" \t\r\n/>", begin);
      return xml.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    }
  }
}

}  // namespace

PackagePath model_path_from(const char* gz_sim_resource_path, const char* ign_gazebo_resource_path,
                            const char* gazebo_model_path) {
  PackagePath out;
  add_model_dirs(out, gz_sim_resource_path, "GZ_SIM_RESOURCE_PATH");
  add_model_dirs(out, ign_gazebo_resource_path, "IGN_GAZEBO_RESOURCE_PATH");
  add_model_dirs(out, gazebo_model_path, "GAZEBO_MODEL_PATH");
  return out;
}

PackagePath model_path_from_environment() {
  return model_path_from(std::getenv("GZ_SIM_RESOURCE_PATH"), std::getenv("IGN_GAZEBO_RESOURCE_PATH"),
                         std::getenv("GAZEBO_MODEL_PATH"));
}

bool is_sdf_file(const std::string& path) {
  std::string xml;
  try {
    xml = read_input_file(path, kMaxUrdfFileBytes, "a robot description");
  } catch (const ConfigError&) {
    return false;
  }
  const std::string root = root_element_name(xml);
  if (root == "sdf") return true;
  if (root == "robot") return false;
  return fs::path(path).extension() == ".sdf";
}

std::string find_model_folder(const std::string& name, const std::string& sdf_dir, const PackagePath& packages,
                              const PackagePath& models) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) return "";
  if (std::string dir = find_package(name, packages); !dir.empty()) return dir;
  std::error_code ec;
  for (const auto& e : models.entries)
    if (fs::is_directory(fs::path(e.dir) / name, ec)) return (fs::path(e.dir) / name).string();
  const fs::path own = fs::path(sdf_dir).lexically_normal();
  if (own.filename() == name && fs::is_directory(own, ec)) return own.string();
  return "";
}

std::string resolve_sdf_uri(const std::string& uri, const std::string& sdf_dir, const PackagePath& packages,
                            const PackagePath& models) {
  const std::string model_scheme = "model://";
  if (uri.rfind(model_scheme, 0) == 0) {
    const std::string rest = uri.substr(model_scheme.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    if (name.empty() || slash == std::string::npos || slash + 1 == rest.size())
      throw ConfigError("expected model://NAME/path/in/model");
    if (name == "." || name == "..") throw ConfigError("'" + name + "' is not a model name");
    // The path stays inside the model's folder, as a package:// path inside its package.
    const fs::path inside = fs::path(rest.substr(slash + 1)).lexically_normal();
    if (inside.is_absolute() || inside.empty() || *inside.begin() == "..")
      throw ConfigError("'" + rest.substr(slash + 1) + "' leads out of model '" + name +
                        "' (a model:// path names a file inside its model folder)");
    const std::string dir = find_model_folder(name, sdf_dir, packages, models);
    if (dir.empty()) {
      std::string looked;
      for (const auto& e : packages.entries) looked += (looked.empty() ? "" : ", ") + e.dir + " (" + e.from + ")";
      for (const auto& e : models.entries) looked += (looked.empty() ? "" : ", ") + e.dir + " (" + e.from + ")";
      throw ConfigError("no model '" + name + "': looked for a folder '" + name + "' in " +
                        (looked.empty() ? std::string("an empty package path and model path") : looked) +
                        " and at the SDF file's own folder " + sdf_dir +
                        " (set robot.package_path, TRACKBENCH_PACKAGE_PATH, ROS_PACKAGE_PATH or GZ_SIM_RESOURCE_PATH "
                        "to the folder that holds the model's folder)");
    }
    return (fs::path(dir) / inside).lexically_normal().string();
  }
  const auto scheme_end = uri.find("://");
  if (scheme_end != std::string::npos && uri.find('/') > scheme_end && uri.rfind("package://", 0) != 0 &&
      uri.rfind("file://", 0) != 0)
    throw ConfigError("the scheme '" + uri.substr(0, scheme_end) +
                      "://' is not supported (model://, package://, file:// or a path relative to the SDF file)");
  return resolve_uri(uri, sdf_dir, packages);
}

RobotModel load_sdf(const std::string& path, const PackagePath& packages, const PackagePath& models) {
  // The file's own faults (missing, unreadable, not a regular file, too large) in load_urdf's words.
  read_input_file(path, kMaxUrdfFileBytes, "an SDF file");
  const std::string sdf_dir = fs::absolute(path).parent_path().lexically_normal().string();

  sdf::ParserConfig config;
  // <include><uri>model://NAME</uri>: the model's folder, found as mesh URIs are.
  config.SetFindCallback([&](const std::string& uri) -> std::string {
    const std::string scheme = "model://";
    if (uri.rfind(scheme, 0) != 0) return "";
    const std::string rest = uri.substr(scheme.size());
    const std::string dir = find_model_folder(rest.substr(0, rest.find('/')), sdf_dir, packages, models);
    if (dir.empty()) return "";
    const fs::path inside = rest.find('/') == std::string::npos ? fs::path() : fs::path(rest.substr(rest.find('/') + 1)).lexically_normal();
    if (!inside.empty() && (inside.is_absolute() || *inside.begin() == "..")) return "";
    return (fs::path(dir) / inside).lexically_normal().string();
  });
  sdf::Root root;
  sdf::Errors errors;
  std::string said;
  {
    QuietSdformat quiet;
    errors = root.Load(path, config);
    said = quiet.said();
  }

  // What the file is, before sdformat's own complaints (it reports a world's missing includes, or
  // "Root object can only contain one model", first).
  if (const sdf::ElementPtr top = root.Element()) {
    if (const sdf::ElementPtr world = first_child(top, "world"))
      sdf_fail(sdf_at(path, world), "a world file (<world name='" + (world->HasAttribute("name") ? world->GetAttribute("name")->GetAsString() : "") +
                                     "'>), not a model: give robot.urdf the robot's model.sdf (the folder a "
                                     "<include><uri> of the world names)");
    int models_in_file = 0;
    sdf::ElementPtr second;
    for (sdf::ElementPtr e = first_child(top, "model"); e; e = e->GetNextElement("model"))
      if (++models_in_file == 2) second = e;
    if (second)
      sdf_fail(sdf_at(path, second), std::to_string(models_in_file) +
                                      " models in one file: give robot.urdf the robot's own model.sdf, with one <model>");
    // A mass that is not a finite number > 0, in trackbench's words with the value sdformat read
    // (sdformat says "invalid inertia" of some and nothing of a mass of 0).
    if (const sdf::ElementPtr model = first_child(top, "model")) {
      const std::string name = model->HasAttribute("name") ? model->GetAttribute("name")->GetAsString() : "";
      for (sdf::ElementPtr link = first_child(model, "link"); link; link = link->GetNextElement("link")) {
        const sdf::ElementPtr inertial = first_child(link, "inertial");
        const sdf::ElementPtr mass = first_child(inertial, "mass");
        if (!mass) continue;
        const double m = mass->Get<double>();
        if (!(m > 0.0) || !std::isfinite(m))
          sdf_fail(sdf_at(path, mass), "model '" + name + "' link '" +
                                        (link->HasAttribute("name") ? link->GetAttribute("name")->GetAsString() : "") +
                                        "': mass must be a finite number > 0, got '" + value_text(inertial, "mass") + "'");
      }
    }
  }
  // XML that does not parse: sdformat says only "Unable to read file" in its errors, and the
  // reason, with the line, on its console.
  if (const auto at = said.find("Error parsing XML in file"); at != std::string::npos) {
    const std::string text = first_line(said.substr(at));
    const auto code_at = text.find("Error="), line_at = text.find("Line number=");
    const std::string code = code_at == std::string::npos ? "" : text.substr(code_at + 6, text.find(' ', code_at) - code_at - 6);
    int line = 0;
    std::string detail;
    if (line_at != std::string::npos) {
      line = std::atoi(text.c_str() + line_at + 12);
      if (const auto colon = text.find(": ", line_at); colon != std::string::npos) detail = " (" + text.substr(colon + 2) + ")";
    }
    sdf_fail(line > 0 ? path + ":" + std::to_string(line) : path, "malformed XML: " + code + detail);
  }
  if (!errors.empty()) {
    const sdf::Error& e = errors.front();
    const std::string file = e.FilePath().value_or(path);
    const int line = e.LineNumber().value_or(0);
    const sdf::ElementPtr model = root.Element() ? first_child(root.Element(), "model") : nullptr;
    const std::string name =
        model && model->HasAttribute("name") ? "model '" + model->GetAttribute("name")->GetAsString() + "': " : "";
    sdf_fail(line > 0 ? file + ":" + std::to_string(line) : file, name + "sdformat refuses it: " + first_line(e.Message()));
  }
  const sdf::Model* model = root.Model();
  if (!model)
    sdf_fail(path, "no <model> in it" + (said.empty() ? std::string() : " (sdformat: " + first_line(said) + ")") +
                   ": give robot.urdf a model.sdf");
  SdfReader reader(path, *model);
  return reader.read(
      {[&](const std::string& uri, const std::string& dir) { return resolve_sdf_uri(uri, dir, packages, models); }, "model"});
}

}  // namespace trackbench
