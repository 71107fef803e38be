#include "controllers/lqr_report.h"

#include <gtest/gtest.h>

#include "controllers/riccati.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

TEST(LqrReport, ServoFormPrintsTheGainBesideThePapers) {
  LqrReportRequest req;
  req.motor = testing::paper_motor();
  const LqrReport rep = make_lqr_report(req);
  ASSERT_EQ(rep.K.cols(), 3);
  EXPECT_NEAR(rep.K_state(0), -0.782091, 5e-6);
  EXPECT_NEAR(rep.K(0, 2), -rep.K_integral, 1e-15);
  ASSERT_EQ(rep.poles.size(), 3);
  const std::string text = format_lqr_report(req, rep);
  for (const char* fragment : {"K_x (on the motor state) = [-0.782091 0.00998683]", "paper: [-0.7824 0.01]",
                               "K_I (integral gain, not printed in the paper) = 0.0142687", "|z| = 0.923758"})
    EXPECT_NE(text.find(fragment), std::string::npos) << fragment << "\n" << text;
}

TEST(LqrReport, TrackingFormGivesATwoByThreeGainAndStablePoles) {
  LqrReportRequest req;
  req.servo = false;
  const LqrReport rep = make_lqr_report(req);
  ASSERT_EQ(rep.K.rows(), 2);
  ASSERT_EQ(rep.K.cols(), 3);
  for (Eigen::Index i = 0; i < rep.poles.size(); ++i) EXPECT_LT(std::abs(rep.poles(i)), 1.0);
  EXPECT_NE(format_lqr_report(req, rep).find("e_theta"), std::string::npos);
}

TEST(LqrReport, RejectsAMotorWhoseOutputHasZeroDcGain) {
  LqrReportRequest req;
  req.motor = testing::paper_motor();
  req.motor.C << 0.0, 1.0;  // the printed C
  EXPECT_THROW(make_lqr_report(req), RiccatiError);
}

}  // namespace
}  // namespace trackbench
