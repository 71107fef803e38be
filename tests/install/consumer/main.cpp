// A program outside the project that uses the installed library through find_package(trackbench).
#include <cstdio>

// Both include forms of the installed headers: the documented one and the tree's own.
#include <trackbench/sim/scenario.h>

#include "core/kinematics.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const trackbench::Scenario sc = trackbench::load_scenario(argv[1]);
  const trackbench::Twist2 t = trackbench::forward_kinematics(sc.wheels.geometry, {5.0, 5.0});
  std::printf("%s %lld %.3f\n", sc.name.c_str(), static_cast<long long>(sc.ticks()), t.v);
  return 0;
}
