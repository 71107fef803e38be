// The reference over a predictive controller's horizon. Observation::horizon holds the samples the
// loop could give (controllers/controller.h); where it holds fewer than the controller plans over
// (a controller on the board sees the reference at t only) the rest is extrapolated from the last
// sample known, its twist held: an arc of constant v and omega, exact for a circle or a line.
#pragma once

#include <vector>

#include "controllers/controller.h"

namespace trackbench {

// The unicycle at `from` after dt_s with its twist held (exact arc; a straight line for omega = 0).
ReferenceSample advance_held_twist(const ReferenceSample& from, double dt_s);

// n samples at obs.t + (i + 1) * period_s: obs.horizon's, then extrapolated from its last one
// (or from obs.reference when the horizon is empty).
std::vector<ReferenceSample> complete_horizon(const Observation& obs, int n, double period_s);

}  // namespace trackbench
