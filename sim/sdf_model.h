// SDF models (a Gazebo model folder's model.sdf) read with libsdformat into the RobotModel that
// load_urdf gives for the URDF twin (docs/physics.md, "SDF models"). Only sim/sdf_model.cpp
// includes sdformat.
#pragma once

#include <string>

#include "sim/package_path.h"
#include "sim/robot_model.h"

namespace trackbench {

// The folders that hold model folders, where model://NAME is looked for after the package path:
// GZ_SIM_RESOURCE_PATH (Gazebo), IGN_GAZEBO_RESOURCE_PATH (Ignition Gazebo), GAZEBO_MODEL_PATH
// (Gazebo classic), in that order; colon-separated, relative entries relative to the working
// folder, empty entries skipped. Entry::from names the variable.
PackagePath model_path_from(const char* gz_sim_resource_path, const char* ign_gazebo_resource_path,
                            const char* gazebo_model_path);
// The same with the three variables read from the environment.
PackagePath model_path_from_environment();

// Whether robot.urdf's file is an SDF model: its root element is <sdf>, or (a root element other
// than <robot>, or none) its name ends in ".sdf". False for a file that cannot be read: load_urdf
// then says why.
bool is_sdf_file(const std::string& path);

// The folder model://NAME stands for: the first of
// 1. the package NAME in `packages` (find_package: ENTRY/NAME, or a package.xml named NAME);
// 2. ENTRY/NAME for each entry of `models` (folders that hold model folders);
// 3. the SDF file's own folder `sdf_dir`, when it is called NAME (a model folder names itself).
// Empty when none is.
std::string find_model_folder(const std::string& name, const std::string& sdf_dir, const PackagePath& packages,
                              const PackagePath& models);

// The absolute path a mesh URI of an SDF file stands for (not checked to exist): model://NAME/path
// inside the folder find_model_folder gives (the path may not lead out of it); package://, file://
// and plain paths (relative to the SDF file's folder) as for a URDF (resolve_uri). Throws
// ConfigError with the reason alone (an unknown scheme, a path that leads out of its model, a
// model found nowhere and every folder looked in).
std::string resolve_sdf_uri(const std::string& uri, const std::string& sdf_dir, const PackagePath& packages,
                            const PackagePath& models);

// Reads one SDF model with libsdformat into a RobotModel in URDF's conventions, then as load_urdf
// does (sim/robot_model_finish.h: meshes read, fixed and massless links lumped, wheel mesh
// collisions fitted):
// - every SDF pose resolved through sdformat's frame graph (relative_to, <frame>s; an older file,
//   SDF 1.6 or before, converted by sdformat first); a link's frame in the model is its parent joint's
//   frame (URDF's child frame), the root link's its own: collisions, visuals and the inertial are
//   expressed in it, the joint origin is that frame in the parent's, the axis is in it;
// - links in tree order (root first; a link's children in the order of their joints' names, as
//   urdfdom orders them, so that a URDF and its SDF twin are the same multibody);
// - joints: fixed, revolute (without limits, or with infinite ones, or the SDF defaults of
//   +-1e16: continuous), continuous, prismatic; an effort or velocity limit that SDF leaves
//   unenforced (negative, infinite) is 0, not given;
// - a link without <inertial> is massless (SDF would give it 1 kg), as a URDF's is;
// - visuals take <material><diffuse>, else a mesh file's own colour, else grey.
// Mesh URIs are resolved by resolve_sdf_uri (relative ones against the folder of the file they are
// written in: an <include merge="true">d model's own), `<include><uri>`s by find_model_folder.
// Throws ConfigError with one line "FILE[:LINE]: model 'NAME' ...: what" (FILE the one an element
// came from) for: a missing, unreadable or too large file (kMaxUrdfFileBytes); XML that does not
// parse ("FILE:LINE: malformed XML: ..."); a file sdformat refuses (its first error); a
// world file or one with several models; a static model; a nested model; a ball, universal,
// revolute2, screw or gearbox joint, or one to the world; links that are not one tree; a mass that
// is not a finite number > 0 or an inertia that is not positive definite; a geometry other than
// box, cylinder, sphere and mesh, a <submesh>; and for meshes as load_urdf does ("FILE:LINE: model
// 'NAME' link 'L' visual 'V': mesh 'URI': what").
RobotModel load_sdf(const std::string& path, const PackagePath& packages = {}, const PackagePath& models = {});

}  // namespace trackbench
