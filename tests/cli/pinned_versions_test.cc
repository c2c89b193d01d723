// The versions a reference was pinned with against the server's: a different model is
// said apart from a different solver, and what the reference does not pin is not compared.
#include <gtest/gtest.h>

#include <vector>

#include "cli/check/pinned_versions.h"

namespace gearrattle::cli {
namespace {

const ServerVersions kServer{"0.2.0", "gearrattle-model-2", "gearrattle-solvers-1", "6.4.1"};

TEST(PinnedVersions, TheSameVersionsWarnOfNothingWhateverTheServerBuild) {
  ServerVersions pinned = kServer;
  pinned.server = "0.1.0";  // a server release alone changes no result
  EXPECT_TRUE(CompareVersions(pinned, kServer).empty());
}

TEST(PinnedVersions, AChangedModelIsSaidApartFromAChangedSolver) {
  const ServerVersions pinned{"0.1.0", "gearrattle-model-1", "gearrattle-solvers-0", "6.4.1"};
  const std::vector<VersionDifference> differences = CompareVersions(pinned, kServer);
  ASSERT_EQ(differences.size(), 2u);
  EXPECT_TRUE(differences[0].model);
  EXPECT_NE(differences[0].text.find("pinned 'gearrattle-model-1', the server runs "
                                     "'gearrattle-model-2'"),
            std::string::npos)
      << differences[0].text;
  EXPECT_NE(differences[0].text.find("pin again"), std::string::npos);
  EXPECT_FALSE(differences[1].model);
  EXPECT_NE(differences[1].text.find("within their tolerances"), std::string::npos);
}

TEST(PinnedVersions, AReferenceWithoutPinnedVersionsIsComparedWithNone) {
  EXPECT_TRUE(CompareVersions(VersionsFromJson(Json()), kServer).empty());
  EXPECT_TRUE(CompareVersions(VersionsFromJson(Json::parse(R"({"model_version": 3})")), kServer)
                  .empty());
}

TEST(PinnedVersions, TheJsonFormReadsBackTheSame) {
  const ServerVersions back = VersionsFromJson(VersionsJson(kServer));
  EXPECT_EQ(back.server, kServer.server);
  EXPECT_EQ(back.model, kServer.model);
  EXPECT_EQ(back.solver, kServer.solver);
  EXPECT_EQ(back.sundials, kServer.sundials);
}

}  // namespace
}  // namespace gearrattle::cli
