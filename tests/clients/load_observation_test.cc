// rbplan-load's wire form of a simulated world's observation
// (client/load/observation_encoding.h): a search-and-rescue world's flat
// observation goes out as landmark_observation, which the wire reads back
// into the same flat observation; a localization world's as its values.

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "client/load/observation_encoding.h"
#include "client/session_config.h"
#include "core/agent/scenario.h"
#include "core/models/search_rescue/search_rescue_model.h"
#include "core/models/search_rescue/search_rescue_scenario.h"
#include "wire/config_conversion.h"
#include "wire/models/search_rescue/search_rescue_codec.h"
#include "world/maps/search_rescue_maps.h"
#include "world/world.h"

namespace rbplan::load {
namespace {

// NaN-aware equality: the flat form marks what was not read with NaN.
bool SameFlat(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i])) return false;
    if (!std::isnan(a[i]) && a[i] != b[i]) return false;
  }
  return true;
}

TEST(LoadObservationTest, SearchRescueWorldsGoOutAsLandmarkObservations) {
  // One room within the scan radius of the start, one within sensing range,
  // one beyond it: a scan at the start reads two and detects on one.
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(1.5, 0.5), 0.01 * Eigen::Matrix2d::Identity(), 0.5},
                       {Eigen::Vector2d(4.0, -3.0), 0.01 * Eigen::Matrix2d::Identity(), 0.5},
                       {Eigen::Vector2d(20.0, 3.0), 0.01 * Eigen::Matrix2d::Identity(), 0.5}};
  const std::shared_ptr<const Scenario> scenario = MakeSearchRescueScenario(options);
  ASSERT_NE(SearchRescueScenarioOf(*scenario), nullptr);
  int readings = 0;
  int detections = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world =
        sim::WorldFactories::BuiltIn().Create(*scenario, seed);
    ASSERT_TRUE(world.ok()) << world.status();
    for (int action : {SearchRescueModel::kScan, SearchRescueModel::kForward,
                       SearchRescueModel::kScan, SearchRescueModel::kTurnLeft}) {
      if ((*world)->done()) break;
      absl::StatusOr<sim::WorldStep> step = (*world)->Step(action);
      ASSERT_TRUE(step.ok()) << step.status();
      absl::StatusOr<EncodedObservation> encoded = EncodeObservation(*scenario, step->observation);
      ASSERT_TRUE(encoded.ok()) << encoded.status();
      ASSERT_TRUE(encoded->landmarks.has_value());
      EXPECT_TRUE(encoded->values.empty());
      // Only what was read is listed, by landmark index.
      for (const auto& reading : encoded->landmarks->readings()) {
        ASSERT_GE(reading.landmark(), 0);
        ASSERT_LT(reading.landmark(), 3);
        EXPECT_EQ(reading.range(), step->observation[3 * reading.landmark()]);
        EXPECT_EQ(reading.bearing(), step->observation[3 * reading.landmark() + 1]);
      }
      // The wire's reading of it gives back the world's flat observation.
      const std::vector<double> flat = FlattenObservation(
          server::LandmarkObservationFromProto(*encoded->landmarks), /*num_landmarks=*/3);
      EXPECT_TRUE(SameFlat(flat, step->observation)) << "seed " << seed << " action " << action;
      readings += encoded->landmarks->readings_size();
      detections += encoded->landmarks->detections_size();

      rbplan::v1::UpdateBeliefRequest request;
      encoded->WriteTo(&request);
      EXPECT_TRUE(request.has_landmark_observation());
      EXPECT_EQ(request.observation_size(), 0);
      rbplan::v1::RunStep run_step;
      encoded->WriteTo(&run_step);
      EXPECT_TRUE(run_step.has_landmark_observation());
      EXPECT_EQ(run_step.observation_size(), 0);
    }
  }
  // The worlds did read and scan: the checks above were not vacuous.
  EXPECT_GT(readings, 10);
  EXPECT_GT(detections, 0);
}

TEST(LoadObservationTest, LocalizationWorldsGoOutAsValues) {
  const std::shared_ptr<const Scenario> scenario = CanonicalScenario();
  absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world =
      sim::WorldFactories::BuiltIn().Create(*scenario, 7);
  ASSERT_TRUE(world.ok()) << world.status();
  absl::StatusOr<sim::WorldStep> step = (*world)->Step(0);
  ASSERT_TRUE(step.ok()) << step.status();
  absl::StatusOr<EncodedObservation> encoded = EncodeObservation(*scenario, step->observation);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  EXPECT_FALSE(encoded->landmarks.has_value());
  EXPECT_EQ(encoded->values, step->observation);
  rbplan::v1::UpdateBeliefRequest request;
  encoded->WriteTo(&request);
  EXPECT_FALSE(request.has_landmark_observation());
  EXPECT_THAT(request.observation(), ::testing::ElementsAreArray(step->observation));
}

// The config of docs/SEARCH_AND_RESCUE.md's load measurement is the map
// family's sar-corridor-8, and stays so when the family changes.
TEST(LoadObservationTest, TheSarCorridor8ConfigIsTheFamilysMap) {
  std::ifstream file(RBPLAN_SOURCE_DIR "/client/load/sar-corridor-8.json");
  ASSERT_TRUE(file) << "cannot read client/load/sar-corridor-8.json";
  std::ostringstream json;
  json << file.rdbuf();
  absl::StatusOr<rbplan::v1::SessionConfig> config = client::SessionConfigFromJson(json.str());
  ASSERT_TRUE(config.ok()) << config.status();
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario = server::ScenarioFromProto(*config);
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  const SearchRescueScenario* in_file = SearchRescueScenarioOf(**scenario);
  ASSERT_NE(in_file, nullptr);
  absl::StatusOr<std::vector<sim::SearchRescueMap>> maps =
      sim::SelectSearchRescueMaps("sar-corridor-8");
  ASSERT_TRUE(maps.ok()) << maps.status();
  ASSERT_EQ(maps->size(), 1u);
  EXPECT_EQ(in_file->options().landmarks.size(), 8u);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(
      server::SearchRescueToProto(*in_file),
      server::SearchRescueToProto(SearchRescueScenario(maps->front().scenario))))
      << "regenerate client/load/sar-corridor-8.json from the map family";
}

}  // namespace
}  // namespace rbplan::load
