#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>

#include <gtest/gtest.h>

namespace
{

TEST(CalibrationApply, SubtractsBiasesAndScales)
{
  const tnav::Observation raw{5, {45, 126, 200}, {30.2, 2.1, 0}, 1001.5};
  tnav::Calibration c;
  EXPECT_TRUE(c.is_identity());
  EXPECT_EQ(tnav::apply(c, raw), raw);
  c.heading_bias = 0.2;
  c.pitch_bias = 0.1;
  c.range_scale = 1.0015;
  c.observer_offset_enu = tnav::Vector3(0.3, -0.4, 0.1);
  const tnav::Observation out = tnav::apply(c, raw);
  EXPECT_NEAR(out.attitude.heading, 30.0, 1e-12);
  EXPECT_NEAR(out.attitude.pitch, 2.0, 1e-12);
  EXPECT_NEAR(out.range, 1000.0, 1e-9);
  // The observer moved by the offset in its own ENU frame.
  const tnav::Vector3 moved = tnav::LocalFrame(raw.observer).enu(out.observer);
  EXPECT_NEAR((moved - c.observer_offset_enu).norm(), 0, 1e-8);
  EXPECT_EQ(out.time, raw.time);
}

TEST(CalibrationApply, PitchStaysInDomain)
{
  tnav::Calibration c;
  c.pitch_bias = -0.5;
  EXPECT_EQ(tnav::apply(c, {0, {0, 0, 0}, {0, 89.8, 0}, 10}).attitude.pitch, 90.0);
}

} // namespace
