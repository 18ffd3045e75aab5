// Where a line of sight passes below the ground, against cases worked by hand.

#include <tnav/core/terrain.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace
{

// 11 x 3 nodes 10 m apart from (0, 0): flat at 0 m except a ridge along x = 50 m, 10 m high, so
// the ground rises linearly from x = 40 to the crest and falls to x = 60.
tnav::HeightGrid ridge()
{
  tnav::HeightGrid g;
  g.dx = 10;
  g.dy = 10;
  g.columns = 11;
  g.rows = 3;
  g.up.assign(33, 0.0);
  for (int r = 0; r < 3; ++r)
  {
    g.up[static_cast<std::size_t>(r) * 11 + 5] = 10;
  }
  return g;
}

TEST(Terrain, HeightBilinear)
{
  const tnav::HeightGrid g = ridge();
  EXPECT_DOUBLE_EQ(g.height_at(50, 7), 10);
  EXPECT_DOUBLE_EQ(g.height_at(45, 13), 5);
  EXPECT_DOUBLE_EQ(g.height_at(57.5, 0), 2.5);
  EXPECT_TRUE(std::isnan(g.height_at(-1, 5)));
  EXPECT_TRUE(std::isnan(g.height_at(50, 20.5)));
}

TEST(Terrain, LevelLineThroughTheRidge)
{
  // At 5 m the line is under the ridge where 10 (1 - |x - 50| / 10) > 5 + margin: with no margin
  // from 45 to 55 m, with 0.5 m from 45.5 to 54.5 m.
  const tnav::HeightGrid g = ridge();
  auto o = tnav::terrain_obstructions(g, {0, 5, 5}, {100, 5, 5}, 0.0);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_NEAR(o[0].from, 45, 1e-9);
  EXPECT_NEAR(o[0].to, 55, 1e-9);
  o = tnav::terrain_obstructions(g, {0, 5, 5}, {100, 5, 5}, 0.5);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_NEAR(o[0].from, 45.5, 1e-9);
  EXPECT_NEAR(o[0].to, 54.5, 1e-9);
}

TEST(Terrain, RisingLineThroughTheRidge)
{
  // The line rises from 0 to 10 m over 100 m (z = x / 10), so along it s = x * sqrt(1.01). On the
  // ridge's near side the ground is x - 40, below which the line is from x = 400 / 9; on its far
  // side 60 - x, up to x = 600 / 11.
  const tnav::HeightGrid g = ridge();
  const auto o = tnav::terrain_obstructions(g, {0, 10, 0}, {100, 10, 10}, 0.0);
  ASSERT_EQ(o.size(), 1u);
  const double k = std::sqrt(1.01);
  EXPECT_NEAR(o[0].from, 400.0 / 9.0 * k, 1e-9);
  EXPECT_NEAR(o[0].to, 600.0 / 11.0 * k, 1e-9);
}

TEST(Terrain, ClearLineAndNoData)
{
  tnav::HeightGrid g = ridge();
  EXPECT_TRUE(tnav::terrain_obstructions(g, {0, 5, 11}, {100, 5, 11}).empty());
  // Without heights at the crest, every cell with the crest as a corner (40 to 60 m) has no ground,
  // and the rest is flat at 0 m: nothing blocks the line.
  for (int r = 0; r < 3; ++r)
  {
    g.up[static_cast<std::size_t>(r) * 11 + 5] = std::nan("");
  }
  EXPECT_TRUE(tnav::terrain_obstructions(g, {0, 5, 5}, {100, 5, 5}, 0.0).empty());
}

TEST(Terrain, TwoRidgesTwoStretches)
{
  tnav::HeightGrid g = ridge();
  for (int r = 0; r < 3; ++r)
  {
    g.up[static_cast<std::size_t>(r) * 11 + 2] = 10; // a second crest at x = 20 m
  }
  const auto o = tnav::terrain_obstructions(g, {0, 5, 5}, {100, 5, 5}, 0.0);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_NEAR(o[0].from, 15, 1e-9);
  EXPECT_NEAR(o[0].to, 25, 1e-9);
  EXPECT_NEAR(o[1].from, 45, 1e-9);
  EXPECT_NEAR(o[1].to, 55, 1e-9);
}

} // namespace
