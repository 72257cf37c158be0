// tools/io/yaml_util.h: OverlayYaml (the parse helpers are exercised by every parser's tests).
#include "tools/io/yaml_util.h"

#include <gtest/gtest.h>

#include "tests/testing/expect_input_error.h"

namespace gvo::tools {
namespace {

// Maps merge at any depth; a list or a scalar of the overlay replaces the base's whole; an
// empty side leaves the other.
TEST(OverlayYaml, MapsMergeAndTheRestIsReplaced) {
  const std::string base = "tdcp: {robust: dcs, robust_k: 3, qc: [1, 2, 3], spp: {mask_deg: 10}}\nvo: {sigma_px: 1}\n";
  const YAML::Node m = ParseYaml(OverlayYaml(base, "a.yaml", "tdcp: {robust_k: 2, qc: [4], spp: {snr: 30}}\n", "b.yaml"), "m");
  EXPECT_EQ(m["tdcp"]["robust"].as<std::string>(), "dcs");
  EXPECT_EQ(m["tdcp"]["robust_k"].as<double>(), 2.0);
  ASSERT_EQ(m["tdcp"]["qc"].size(), 1u);
  EXPECT_EQ(m["tdcp"]["qc"][0].as<int>(), 4);
  EXPECT_EQ(m["tdcp"]["spp"]["mask_deg"].as<int>(), 10);
  EXPECT_EQ(m["tdcp"]["spp"]["snr"].as<int>(), 30);
  EXPECT_EQ(m["vo"]["sigma_px"].as<int>(), 1);
  EXPECT_EQ(ParseYaml(OverlayYaml(base, "a", "", "b"), "m")["tdcp"]["robust_k"].as<double>(), 3.0);
  EXPECT_EQ(ParseYaml(OverlayYaml("", "a", "x: 1\n", "b"), "m")["x"].as<int>(), 1);
  EXPECT_EQ(OverlayYaml("", "a", "", "b"), "{}\n");
  // a map over a scalar replaces it
  EXPECT_EQ(ParseYaml(OverlayYaml("x: 1\n", "a", "x: {y: 2}\n", "b"), "m")["x"]["y"].as<int>(), 2);
  testing::ExpectInputError([] { OverlayYaml("x: [1\n", "a.yaml", "y: 1\n", "b.yaml"); }, {"a.yaml"});
  testing::ExpectInputError([] { OverlayYaml("x: 1\n", "a.yaml", "y: [1\n", "b.yaml"); }, {"b.yaml"});
}

}  // namespace
}  // namespace gvo::tools
