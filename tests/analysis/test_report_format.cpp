// The report's labels of grid values (analysis/ReportFormat.hpp): short key names, whole ones
// where two keys would share a short name. Reference: the study layout's key names
// (docs/STUDY_LAYOUT.md); an uncertain study varies particles.friction and walls.friction at once.
#include <gtest/gtest.h>

#include "analysis/ReportFormat.hpp"

using namespace riser::analysis;
using nlohmann::json;

TEST(ValuesLabel, ShortensKeysAndNamesTheVelocityU) {
  EXPECT_EQ(valuesLabel(json{{"gas.superficial_velocity", 5.5}, {"particles.restitution", 0.9}}),
            "U=5.5, restitution=0.9");
  EXPECT_EQ(groupLabel(json::object()), "all points");
}

TEST(ValuesLabel, KeepsWholeTheKeysThatShareAShortName) {
  EXPECT_EQ(valuesLabel(json{{"particles.friction", 0.3}, {"particles.diameter", 5e-4}, {"walls.friction", 0.2}}),
            "diameter=0.0005, particles.friction=0.3, walls.friction=0.2");
}
