#include <gtest/gtest.h>

#include <cmath>

#include "cmlarm/preset.hpp"

using namespace cmlarm;

TEST(Preset, ThePapersConfigurations) {
  const ArmSpec paper = preset("paper");
  ASSERT_EQ(paper.segments.size(), 3u);
  EXPECT_EQ(paper.segments[2].states, 29);
  EXPECT_TRUE(paper.segments[0].ring);
  EXPECT_FALSE(paper.constrained);
  const ArmSpec c = preset("constrained");
  EXPECT_TRUE(c.constrained);
  ASSERT_EQ(c.segments.size(), 3u);
  EXPECT_FALSE(c.segments[1].ring);
  EXPECT_DOUBLE_EQ(c.segments[2].length, 0.5);
  EXPECT_NEAR(c.segments[2].span, M_PI / 2, 1e-15);
  const ArmSpec ring12 = preset("ring12");
  ASSERT_EQ(ring12.segments.size(), 12u);
  EXPECT_EQ(ring12.segments[11].states, 67);
  EXPECT_EQ(ring12.name, "ring12");
  EXPECT_THROW(preset("ring13"), std::invalid_argument);
  EXPECT_THROW(preset("ring1x"), std::invalid_argument);
  EXPECT_EQ(preset_names().size(), 4u);
  EXPECT_NO_THROW(check_spec(ring12));
}
