// The viewer's JSON and page (client/viewer/) without a browser: escaping
// that keeps the data inside its <script> element, NaN as null, the
// particle cap, and the compiled-in template with its data in place.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "client/viewer/viewer_document.h"
#include "client/viewer/viewer_page.h"
#include "gtest/gtest.h"

namespace rbplan::viewer {
namespace {

TEST(ViewerJsonTest, EscapesWhatCouldEndTheScriptElement) {
  ViewerDocument document;
  document.title = "a </script><b> & \"quoted\"\n";
  const std::string json = ViewerJson(document);
  EXPECT_EQ(json.find("</script>"), std::string::npos) << json;
  EXPECT_EQ(json.find('<'), std::string::npos) << json;
  EXPECT_NE(json.find("\\u003c/script\\u003e\\u003cb\\u003e \\u0026 \\\"quoted\\\"\\n"),
            std::string::npos)
      << json;
}

TEST(ViewerJsonTest, NonFiniteNumbersAreNull) {
  ViewerDocument document;
  ViewerEpisode episode;
  ViewerFrame frame;
  ViewerBelief belief;
  belief.ess = std::numeric_limits<double>::quiet_NaN();
  belief.mean = {1.5, -2.25, std::numeric_limits<double>::infinity()};
  frame.belief = belief;
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"mean\":[1.5,-2.25,null]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ess\":null"), std::string::npos) << json;
  EXPECT_EQ(json.find("nan"), std::string::npos) << json;
  EXPECT_EQ(json.find("inf"), std::string::npos) << json;
}

TEST(ViewerJsonTest, FrameWithoutBeliefOrPlan) {
  ViewerDocument document;
  ViewerEpisode episode;
  episode.frames.emplace_back();
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"true_state\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"belief\":null,\"plan\":null"), std::string::npos) << json;
}

TEST(HeaviestParticlesTest, KeepsTheHeaviestInTheirOrder) {
  std::vector<ViewerParticle> particles;
  for (double w : {0.1, 0.4, 0.05, 0.3, 0.15}) particles.push_back(ViewerParticle{w, {w}, {}, {}});
  const std::vector<ViewerParticle> kept = HeaviestParticles(particles, 3);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_DOUBLE_EQ(kept[0].weight, 0.4);
  EXPECT_DOUBLE_EQ(kept[1].weight, 0.3);
  EXPECT_DOUBLE_EQ(kept[2].weight, 0.15);
  EXPECT_EQ(HeaviestParticles(particles, 10).size(), 5u);
  EXPECT_TRUE(HeaviestParticles(particles, 0).empty());
}

TEST(ViewerHtmlTest, TemplateCarriesTheData) {
  ViewerDocument document;
  document.title = "unique-title-1234";
  const std::string html = ViewerHtml(document);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("/*RBPLAN_VIEWER_DATA*/"), std::string::npos);
  EXPECT_NE(html.find("<script id=\"episode-data\" type=\"application/json\">{\"format\":"
                      "\"rbplan-viewer/1\",\"title\":\"unique-title-1234\""),
            std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(ViewerHtmlTest, WriteRefusesAnEmptyPathAndReportsAMissingDirectory) {
  EXPECT_FALSE(WriteViewerHtml(ViewerDocument{}, "").ok());
  EXPECT_FALSE(WriteViewerHtml(ViewerDocument{}, "/nonexistent-dir/x/page.html").ok());
}

}  // namespace
}  // namespace rbplan::viewer
