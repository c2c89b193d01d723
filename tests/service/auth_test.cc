// The bearer-token check (server/src/auth.*) on its own; tests/fault/test_access.py
// drives the same check through real TLS and plaintext servers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "src/auth.h"

namespace gearrattle::server {
namespace {

constexpr const char* kToken = "s3cret-Token_value";

grpc::StatusCode Check(const std::string& path, const char* authorization) {
  BearerTokenCheck check(kToken);
  grpc::AuthMetadataProcessor::InputMetadata metadata;
  const std::string path_key = ":path";
  const std::string authorization_key = "authorization";
  metadata.emplace(path_key, path);
  if (authorization != nullptr) metadata.emplace(authorization_key, authorization);
  grpc::AuthMetadataProcessor::OutputMetadata consumed;
  grpc::AuthMetadataProcessor::OutputMetadata response;
  return check.Process(metadata, nullptr, &consumed, &response).error_code();
}

constexpr const char* kDescribe = "/gearrattle.v1.GearRattle/Describe";

TEST(BearerTokenCheck, AdmitsTheRightTokenOnly) {
  EXPECT_EQ(Check(kDescribe, "Bearer s3cret-Token_value"), grpc::StatusCode::OK);
  EXPECT_EQ(Check(kDescribe, nullptr), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "Bearer s3cret-Token_valu"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "Bearer s3cret-Token_valuee"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "Bearer S3cret-Token_value"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "s3cret-Token_value"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "Basic s3cret-Token_value"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Check(kDescribe, "Bearer "), grpc::StatusCode::UNAUTHENTICATED);
}

TEST(BearerTokenCheck, ExemptsTheHealthServiceAlone) {
  EXPECT_EQ(Check("/grpc.health.v1.Health/Check", nullptr), grpc::StatusCode::OK);
  EXPECT_EQ(Check("/grpc.health.v1.Health/Watch", nullptr), grpc::StatusCode::OK);
  EXPECT_EQ(Check("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", nullptr),
            grpc::StatusCode::UNAUTHENTICATED);
  // A look-alike prefix is not the health service.
  EXPECT_EQ(Check("/grpc.health.v1.HealthX/Check", nullptr), grpc::StatusCode::UNAUTHENTICATED);
}

TEST(ConstantTimeEquals, ComparesWholeStringsOfAnyLength) {
  EXPECT_TRUE(ConstantTimeEquals("abc", "abc"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abd"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abcd"));
  EXPECT_FALSE(ConstantTimeEquals("", "a"));
}

TEST(ReadTokenFile, TakesTheTrimmedFirstLineAndRefusesAnEmptyFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("gearrattle-auth-test-" + std::to_string(::testing::UnitTest::GetInstance()
                                                                  ->random_seed()));
  {
    std::ofstream(path) << "  tok-en \r\nsecond line\n";
  }
  EXPECT_EQ(ReadTokenFile(path.string()), "tok-en");
  {
    std::ofstream(path) << " \n";
  }
  EXPECT_THROW(ReadTokenFile(path.string()), std::runtime_error);
  std::filesystem::remove(path);
  EXPECT_THROW(ReadTokenFile(path.string()), std::runtime_error);
}

}  // namespace
}  // namespace gearrattle::server
