#include <gtest/gtest.h>

#include <LinearMath/btScalar.h>
#include <LinearMath/btVector3.h>

TEST(BulletBuild, UsesDoublePrecisionScalars) {
  // Linking the single-precision libraries with BT_USE_DOUBLE_PRECISION (or the reverse) can
  // link and then crash or compute garbage: assert both the type and a value that needs doubles.
  EXPECT_EQ(sizeof(btScalar), 8u);
  // 1 + 1e-12 is 1 in single precision (eps 1.2e-7) and distinct in double (eps 2.2e-16).
  const btVector3 v(btScalar(1.0) + btScalar(1e-12), 0.0, 0.0);
  EXPECT_NE(v.x(), btScalar(1.0));
  EXPECT_NEAR((v - btVector3(1.0, 0.0, 0.0)).x(), 1e-12, 1e-16);
}
