// The steady-state cache: canonical keys, the memory LRU, the SQLite backend, the
// choice of backend from --cache, and single flight.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <latch>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cache/cache.h"
#include "cache/cache_key.h"
#include "cache/memory_lru.h"
#include "cache/single_flight.h"
#include "cache/sqlite_cache.h"
#include "cache/tiered_cache.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "src/steady_cache.h"

namespace gearrattle::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A fresh directory per test, removed with everything in it afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("gearrattle-cache-test-" + std::to_string(::getpid()) + "-" +
             info->test_suite_name() + "-" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------------------------------
// Keys

core::Model DefaultModel() {
  return core::ResolveModel(core::GearPairSpec{}, core::LoadingSpec{},
                            core::DampingLaw::kNonlinear)
      .model;
}

std::string SteadyKey(const core::Model& model,
                      const core::SteadyStateOptions& options = {},
                      std::string_view salt = "") {
  return SteadyStateCacheKey(model, options, salt);
}

bool BitwiseEqual(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool BitwiseEqual(const core::Model& a, const core::Model& b) {
  return BitwiseEqual(a.mass_kg, b.mass_kg) && BitwiseEqual(a.half_backlash_m, b.half_backlash_m) &&
         BitwiseEqual(a.stiffness_n_per_m, b.stiffness_n_per_m) &&
         BitwiseEqual(a.damping_n_s_per_m, b.damping_n_s_per_m) &&
         BitwiseEqual(a.mean_force_n, b.mean_force_n) &&
         BitwiseEqual(a.force_amplitude_n, b.force_amplitude_n) &&
         BitwiseEqual(a.omega_rad_s, b.omega_rad_s) && BitwiseEqual(a.phase_rad, b.phase_rad) &&
         a.damping_law == b.damping_law;
}

TEST(Sha256Hex, MatchesTheFipsKnownAnswerForAbc) {
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256Hex, MatchesTheKnownDigestOfNoBytes) {
  EXPECT_EQ(Sha256Hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(SteadyStateCacheKey, IsSixtyFourLowerCaseHexCharacters) {
  const std::string key = SteadyKey(DefaultModel());
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos) << key;
}

TEST(SteadyStateCacheKey, IsTheSameForTheSameInputs) {
  EXPECT_EQ(SteadyKey(DefaultModel()), SteadyKey(DefaultModel()));
}

// Pins the encoding of a model given in literals (no libm in the way). The expected
// key was reproduced independently (Python struct + hashlib) from the layout written
// out in cache_key.h. If this fails, the encoding or a version in the header changed:
// bump kCacheKeySchemaVersion (or the version that moved) and update the expected key
// in the same change. (Schema 2 appended the free-flight damping as it acts and the
// harmonics, schema 3 the forcing cycles and the mesh wave, schema 4 the averaging
// options; the key below was recomputed the same independent way, which reproduced
// the previous schema's key first. It was recomputed again, reproducing the old key
// first, when kSolverVersion became gearrattle-solvers-2.)
TEST(SteadyStateCacheKey, OfAFixedModelIsPinned) {
  core::Model model;
  model.mass_kg = 0.125;
  model.half_backlash_m = 5e-5;
  model.stiffness_n_per_m = 1e8;
  model.damping_n_s_per_m = 353.5;
  model.mean_force_n = 600.0;
  model.force_amplitude_n = 1200.0;
  model.omega_rad_s = 125.0;
  model.phase_rad = 0.0;
  EXPECT_EQ(SteadyKey(model, {}, "pinned"),
            "f5f3db71dcb8d6f48d218428723d72ab0b5216cf00c5de538ed86478bbae4ccc");
}

TEST(SteadyStateCacheKey, SeparatesEveryInputOfTheMeshWave) {
  core::Model base = DefaultModel();
  base.mesh = core::MeshStiffnessWave{1, 0.8e8, 1.2e8, 1.6, 0.0, 0.0, 0};
  const std::string key = SteadyKey(base);
  EXPECT_NE(key, SteadyKey(DefaultModel()));
  std::vector<core::Model> changed(7, base);
  changed[0].mesh->mesh_cycles = 2;
  changed[1].mesh->single_pair_n_per_m = 0.81e8;
  changed[2].mesh->double_pair_n_per_m = 1.21e8;
  changed[3].mesh->contact_ratio = 1.61;
  changed[4].mesh->mesh_phase_rad = 0.1;
  changed[5].mesh->driven_side_phase_rad = 0.1;
  changed[6].forcing_cycles = 2;
  for (const core::Model& m : changed) EXPECT_NE(SteadyKey(m), key);
}

TEST(SteadyStateCacheKey, FoldsNegativeZeroToPositiveZero) {
  core::Model positive = DefaultModel();
  positive.phase_rad = 0.0;
  core::Model negative = positive;
  negative.phase_rad = -0.0;
  core::SteadyStateOptions positive_options;
  positive_options.initial_state = {0.0, 0.0};
  core::SteadyStateOptions negative_options;
  negative_options.initial_state = {-0.0, -0.0};
  ASSERT_TRUE(std::signbit(negative.phase_rad));
  EXPECT_EQ(SteadyKey(positive, positive_options), SteadyKey(negative, negative_options));
}

TEST(SteadyStateCacheKey, IsTheSameForOmittedAndSpelledOutDefaults) {
  core::GearPairSpec gear;
  gear.pinion_teeth = 25;
  gear.gear_teeth = 46;
  gear.module_mm = 2.0;
  gear.pressure_angle_deg = 20.0;
  gear.pinion_inertia_kg_m2 = 1.39e-4;
  gear.gear_inertia_kg_m2 = 1.63e-4;
  gear.half_backlash_m = 50e-6;
  gear.mesh_stiffness_n_per_m = 1e8;
  gear.damping_ratio = 0.05;
  core::LoadingSpec loading;
  loading.mean_force_n = 600.0;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 20.0;
  loading.phase_rad = 0.0;
  const core::Model spelled_out =
      core::ResolveModel(gear, loading, core::DampingLaw::kNonlinear).model;

  core::SteadyStateOptions explicit_options;
  explicit_options.x_tolerance_m = core::SteadyStateOptions{}.EffectiveTolerance();

  ASSERT_TRUE(BitwiseEqual(spelled_out, DefaultModel()));
  EXPECT_EQ(SteadyKey(spelled_out, explicit_options), SteadyKey(DefaultModel()));
}

// The key is over the resolved model, so two loadings share a key exactly when they
// resolve to the same doubles. Torques resolve through eq. 5 and 6 (with rounding);
// the force pair they resolve to, given as a force pair, resolves to the same bits.
TEST(SteadyStateCacheKey, IsTheSameForTorquesAndTheForcePairTheyResolveTo) {
  core::LoadingSpec by_torques;
  by_torques.torques = core::TorqueLoading{/*driving_mean_nm=*/12.0,
                                           /*driving_amplitude_nm=*/20.0,
                                           /*load_mean_nm=*/-3.0,
                                           /*load_amplitude_nm=*/4.0};
  const core::Model from_torques =
      core::ResolveModel({}, by_torques, core::DampingLaw::kNonlinear).model;

  core::LoadingSpec by_forces;
  by_forces.mean_force_n = from_torques.mean_force_n;
  by_forces.force_amplitude_n = from_torques.force_amplitude_n;
  const core::Model from_forces =
      core::ResolveModel({}, by_forces, core::DampingLaw::kNonlinear).model;

  ASSERT_TRUE(BitwiseEqual(from_torques, from_forces));
  EXPECT_EQ(SteadyKey(from_torques), SteadyKey(from_forces));
}

TEST(SteadyStateCacheKey, DiffersForResolvedModelsOneBitApart) {
  core::Model nudged = DefaultModel();
  nudged.mean_force_n = std::nextafter(nudged.mean_force_n, 1e9);
  EXPECT_NE(SteadyKey(nudged), SteadyKey(DefaultModel()));
}

TEST(SteadyStateCacheKey, DiffersForEachModelValue) {
  const std::string base = SteadyKey(DefaultModel());
  double core::Model::*const fields[] = {
      &core::Model::mass_kg,          &core::Model::half_backlash_m,
      &core::Model::stiffness_n_per_m, &core::Model::damping_n_s_per_m,
      &core::Model::mean_force_n,     &core::Model::force_amplitude_n,
      &core::Model::omega_rad_s,      &core::Model::phase_rad};
  for (double core::Model::*field : fields) {
    core::Model changed = DefaultModel();
    changed.*field = changed.*field * 1.5 + 0.25;
    EXPECT_NE(SteadyKey(changed), base);
  }
  core::Model linear = DefaultModel();
  linear.damping_law = core::DampingLaw::kLinear;
  EXPECT_NE(SteadyKey(linear), base);
}

TEST(SteadyStateCacheKey, DiffersForEachHarmonicValueAndTheFreeFlightDamping) {
  const std::string base = SteadyKey(DefaultModel());
  core::Model harmonic = DefaultModel();
  harmonic.harmonics = {{2, 100.0, 0.5}};
  const std::string with_harmonic = SteadyKey(harmonic);
  EXPECT_NE(with_harmonic, base);
  core::Model changed = harmonic;
  changed.harmonics[0].order = 3;
  EXPECT_NE(SteadyKey(changed), with_harmonic);
  changed = harmonic;
  changed.harmonics[0].amplitude_n = 101.0;
  EXPECT_NE(SteadyKey(changed), with_harmonic);
  changed = harmonic;
  changed.harmonics[0].phase_rad = 0.6;
  EXPECT_NE(SteadyKey(changed), with_harmonic);
  core::Model damped = DefaultModel();
  damped.free_flight_damping_n_s_per_m = 10.0;
  EXPECT_NE(SteadyKey(damped), base);
  // The law's own value spelled out is the same computation: the same key.
  core::Model spelled_out = DefaultModel();
  spelled_out.free_flight_damping_n_s_per_m = 0.0;  // GSND's
  EXPECT_EQ(SteadyKey(spelled_out), base);
}

TEST(SteadyStateCacheKey, DiffersForADifferentInitialState) {
  core::SteadyStateOptions options;
  options.initial_state = {1e-6, 0.0};
  EXPECT_NE(SteadyKey(DefaultModel(), options), SteadyKey(DefaultModel()));
  options.initial_state = {0.0, 1e-3};
  EXPECT_NE(SteadyKey(DefaultModel(), options), SteadyKey(DefaultModel()));
}

TEST(SteadyStateCacheKey, DiffersForADifferentSolverOrCvodeSetting) {
  core::SteadyStateOptions cvode;
  cvode.solver.kind = core::SolverKind::kCvode;
  const std::string cvode_key = SteadyKey(DefaultModel(), cvode);
  EXPECT_NE(cvode_key, SteadyKey(DefaultModel()));

  core::SteadyStateOptions bdf = cvode;
  bdf.solver.cvode.method = core::CvodeMethod::kBdf;
  core::SteadyStateOptions rtol = cvode;
  rtol.solver.cvode.relative_tolerance = 1e-8;
  core::SteadyStateOptions atol = cvode;
  atol.solver.cvode.absolute_tolerance_m = 1e-14;
  for (const auto& changed : {bdf, rtol, atol}) {
    EXPECT_NE(SteadyKey(DefaultModel(), changed), cvode_key);
  }
}

TEST(SteadyStateCacheKey, IgnoresCvodeSettingsForTheExactSolver) {
  core::SteadyStateOptions options;
  options.solver.cvode.relative_tolerance = 1e-6;
  options.solver.cvode.method = core::CvodeMethod::kBdf;
  EXPECT_EQ(SteadyKey(DefaultModel(), options), SteadyKey(DefaultModel()));
}

TEST(SteadyStateCacheKey, DiffersForEachOptionThatChangesTheResult) {
  const std::string base = SteadyKey(DefaultModel());
  core::SteadyStateOptions tolerance;
  tolerance.x_tolerance_m = 1e-12;
  core::SteadyStateOptions periods;
  periods.max_periods = 100;
  core::SteadyStateOptions multiplicity;
  multiplicity.max_multiplicity = 4;
  core::SteadyStateOptions samples;
  samples.samples_per_period = 512;
  for (const auto& changed : {tolerance, periods, multiplicity, samples}) {
    EXPECT_NE(SteadyKey(DefaultModel(), changed), base);
  }
}

TEST(SteadyStateCacheKey, IgnoresWhetherTheOrbitIsKeptInTheAnswer) {
  core::SteadyStateOptions without_orbit;
  without_orbit.keep_orbit_samples = false;
  EXPECT_EQ(SteadyKey(DefaultModel(), without_orbit), SteadyKey(DefaultModel()));
}

TEST(SteadyStateCacheKey, DiffersForADifferentSalt) {
  EXPECT_NE(SteadyKey(DefaultModel(), {}, "replica-a"), SteadyKey(DefaultModel(), {}, ""));
  EXPECT_NE(SteadyKey(DefaultModel(), {}, "replica-a"),
            SteadyKey(DefaultModel(), {}, "replica-b"));
}

TEST(SteadyStateCacheKey, RejectsANonFiniteValueNamingTheField) {
  core::Model model = DefaultModel();
  model.omega_rad_s = std::nan("");
  try {
    SteadyKey(model);
    FAIL() << "a NaN entered a key";
  } catch (const core::InvalidInputError& e) {
    ASSERT_EQ(e.violations().size(), 1u);
    EXPECT_EQ(e.violations()[0].field, "model.omega_rad_s");
  }
}

TEST(SimulationCacheKey, DiffersFromTheSteadyKeyOfTheSameModel) {
  EXPECT_NE(SimulationCacheKey(DefaultModel(), {}, ""), SteadyKey(DefaultModel()));
}

TEST(SimulationCacheKey, IgnoresTheBlockSize) {
  core::SimulationOptions small_blocks;
  small_blocks.block_size = 16;
  EXPECT_EQ(SimulationCacheKey(DefaultModel(), small_blocks, ""),
            SimulationCacheKey(DefaultModel(), {}, ""));
}

TEST(SimulationCacheKey, DiffersForADifferentSpanOrSampling) {
  const std::string base = SimulationCacheKey(DefaultModel(), {}, "");
  core::SimulationOptions longer;
  longer.t_end_s = 0.2;
  core::SimulationOptions stepped;
  stepped.sample_dt_s = 1e-4;
  core::SimulationOptions at_times;
  at_times.sample_times_s = {0.01, 0.02};
  core::SimulationOptions at_other_times;
  at_other_times.sample_times_s = {0.01, 0.03};
  for (const auto& changed : {longer, stepped, at_times}) {
    EXPECT_NE(SimulationCacheKey(DefaultModel(), changed, ""), base);
  }
  EXPECT_NE(SimulationCacheKey(DefaultModel(), at_times, ""),
            SimulationCacheKey(DefaultModel(), at_other_times, ""));
}

// ---------------------------------------------------------------------------------------
// Memory LRU

TEST(MemoryLruCache, MissesAnAbsentKey) {
  MemoryLruCache cache(4);
  EXPECT_EQ(cache.Get("absent"), std::nullopt);
}

TEST(MemoryLruCache, ReturnsWhatWasPut) {
  MemoryLruCache cache(4);
  cache.Put("k", std::string("v\0w", 3));
  EXPECT_EQ(cache.Get("k"), std::string("v\0w", 3));
}

TEST(MemoryLruCache, AnswersFromMemoryCountingTheHitButNotTheMiss) {
  LocalCacheCounters counters;
  MemoryLruCache cache(4, MemoryLruCache::kDefaultMaxBytes, &counters);
  EXPECT_EQ(cache.GetIfInMemory("k"), std::nullopt);
  cache.Put("k", "v");
  EXPECT_EQ(cache.GetIfInMemory("k"), "v");
  const CacheTierCounters& memory = counters.Tier("memory");
  EXPECT_EQ(memory.hits.load(), 1u);
  EXPECT_EQ(memory.misses.load(), 0u);  // the full Get after a memory miss counts it
}

TEST(MemoryLruCache, EvictsTheLeastRecentlyUsedEntryWhenFull) {
  MemoryLruCache cache(2);
  cache.Put("a", "1");
  cache.Put("b", "2");
  ASSERT_TRUE(cache.Get("a").has_value());  // now b is the least recently used
  cache.Put("c", "3");
  EXPECT_EQ(cache.Get("b"), std::nullopt);
  EXPECT_EQ(cache.Get("a"), "1");
  EXPECT_EQ(cache.Get("c"), "3");
}

TEST(MemoryLruCache, CountsAReplacementAsAUse) {
  MemoryLruCache cache(2);
  cache.Put("a", "1");
  cache.Put("b", "2");
  cache.Put("a", "1'");  // a is the most recently used again
  cache.Put("c", "3");
  EXPECT_EQ(cache.Get("a"), "1'");
  EXPECT_EQ(cache.Get("b"), std::nullopt);
  EXPECT_EQ(cache.size(), 2u);
}

TEST(MemoryLruCache, NeverHoldsMoreThanItsCapacity) {
  MemoryLruCache cache(10);
  for (int i = 0; i < 100; ++i) cache.Put("key" + std::to_string(i), "value");
  EXPECT_EQ(cache.size(), 10u);
  for (int i = 90; i < 100; ++i) EXPECT_TRUE(cache.Get("key" + std::to_string(i)));
  EXPECT_FALSE(cache.Get("key89"));
}

TEST(MemoryLruCache, WithZeroCapacityStoresNothing) {
  MemoryLruCache cache(0);
  cache.Put("k", "v");
  EXPECT_EQ(cache.Get("k"), std::nullopt);
  EXPECT_EQ(cache.size(), 0u);
}

TEST(MemoryLruCache, StaysWithinItsBoundUnderConcurrentUse) {
  MemoryLruCache cache(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&cache, t] {
      for (int i = 0; i < 2000; ++i) {
        const std::string key = std::to_string((t * 7 + i) % 32);
        cache.Put(key, key);
        if (const auto value = cache.Get(key)) {
          EXPECT_EQ(*value, key);
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(cache.size(), 8u);
}

TEST(MemoryLruCache, DescribesItsBound) {
  EXPECT_EQ(MemoryLruCache(1024).Describe(), "memory(lru 1024)");
}

// ---------------------------------------------------------------------------------------
// SQLite

// Runs SQL on the cache file through a connection of its own, as another process or a
// damaged disk would.
void ExecuteSql(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string error = message != nullptr ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << error;
}

std::string QueryText(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK);
  std::string text;
  if (sqlite3_step(statement) == SQLITE_ROW) {
    const unsigned char* value = sqlite3_column_text(statement, 0);
    if (value != nullptr) text = reinterpret_cast<const char*>(value);
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return text;
}

std::unique_ptr<SqliteCache> OpenOrDie(const fs::path& file) {
  std::string error;
  std::unique_ptr<SqliteCache> cache = SqliteCache::Open(file.string(), &error);
  EXPECT_NE(cache, nullptr) << error;
  return cache;
}

TEST(SqliteCache, HitsAfterAMissAndAPut) {
  TempDir dir;
  auto cache = OpenOrDie(dir.path() / "cache.sqlite");
  ASSERT_NE(cache, nullptr);
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  const std::string value("binary\0value\xff", 13);
  cache->Put("k", value);
  EXPECT_EQ(cache->Get("k"), value);
}

TEST(SqliteCache, ReplacesTheValueOfAnExistingKey) {
  TempDir dir;
  auto cache = OpenOrDie(dir.path() / "cache.sqlite");
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "old");
  cache->Put("k", "new");
  EXPECT_EQ(cache->Get("k"), "new");
  EXPECT_EQ(QueryText(dir.path() / "cache.sqlite", "SELECT count(*) FROM entries"), "1");
}

TEST(SqliteCache, StoresAnEmptyValue) {
  TempDir dir;
  auto cache = OpenOrDie(dir.path() / "cache.sqlite");
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "");
  EXPECT_EQ(cache->Get("k"), "");
}

TEST(SqliteCache, KeepsEntriesAcrossReopeningTheFile) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  OpenOrDie(file)->Put("k", "persisted");
  auto reopened = OpenOrDie(file);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(reopened->Get("k"), "persisted");
}

TEST(SqliteCache, SharesTheFileBetweenTwoConnections) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  auto first = OpenOrDie(file);
  auto second = OpenOrDie(file);
  ASSERT_TRUE(first && second);
  first->Put("k", "from first");
  EXPECT_EQ(second->Get("k"), "from first");
}

TEST(SqliteCache, UsesWriteAheadLogging) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  ASSERT_NE(OpenOrDie(file), nullptr);
  EXPECT_EQ(QueryText(file, "PRAGMA journal_mode"), "wal");
}

TEST(SqliteCache, CreatesMissingParentDirectories) {
  TempDir dir;
  const fs::path file = dir.path() / "a" / "b" / "cache.sqlite";
  auto cache = OpenOrDie(file);
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "v");
  EXPECT_TRUE(fs::exists(file));
  EXPECT_EQ(cache->Describe(), "sqlite:" + file.string());
}

TEST(SqliteCache, DropsACorruptedValueAndReportsAMiss) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  auto cache = OpenOrDie(file);
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "the value");
  ExecuteSql(file, "UPDATE entries SET value = X'7468652076616c7565ff' WHERE key = 'k'");
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_EQ(QueryText(file, "SELECT count(*) FROM entries WHERE key = 'k'"), "0");
  cache->Put("k", "recomputed");  // and the slot is usable again
  EXPECT_EQ(cache->Get("k"), "recomputed");
}

TEST(SqliteCache, DropsAnEntryOfAnotherSchemaVersion) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  auto cache = OpenOrDie(file);
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "v");
  ExecuteSql(file, "UPDATE entries SET schema = " +
                       std::to_string(kCacheEntrySchemaVersion + 1) + " WHERE key = 'k'");
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_EQ(QueryText(file, "SELECT count(*) FROM entries"), "0");
}

TEST(SqliteCache, DropsAnEntryOfAnotherModelVersion) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  auto cache = OpenOrDie(file);
  ASSERT_NE(cache, nullptr);
  cache->Put("k", "v");
  ExecuteSql(file, "UPDATE entries SET model_version = 'gearrattle-model-0' WHERE key = 'k'");
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_EQ(QueryText(file, "SELECT count(*) FROM entries"), "0");
}

TEST(SqliteCache, StoresTheChecksumSchemaAndVersionBesideTheValue) {
  TempDir dir;
  const fs::path file = dir.path() / "cache.sqlite";
  OpenOrDie(file)->Put("k", "abc");
  EXPECT_EQ(QueryText(file, "SELECT checksum FROM entries WHERE key = 'k'"), Sha256Hex("abc"));
  EXPECT_EQ(QueryText(file, "SELECT schema FROM entries WHERE key = 'k'"),
            std::to_string(kCacheEntrySchemaVersion));
  EXPECT_EQ(QueryText(file, "SELECT model_version FROM entries WHERE key = 'k'"),
            CacheEntryModelVersion());
}

TEST(SqliteCache, FailsToOpenAPathBelowARegularFile) {
  TempDir dir;
  std::ofstream(dir.path() / "plain-file") << "not a directory";
  std::string error;
  EXPECT_EQ(SqliteCache::Open((dir.path() / "plain-file" / "cache.sqlite").string(), &error),
            nullptr);
  EXPECT_THAT(error, HasSubstr("plain-file"));
}

TEST(SqliteCache, FailsToOpenAFileThatIsNotADatabase) {
  TempDir dir;
  const fs::path file = dir.path() / "garbage.sqlite";
  std::ofstream(file) << std::string(8192, 'x');
  EXPECT_EQ(SqliteCache::Open(file.string(), nullptr), nullptr);
}

// ---------------------------------------------------------------------------------------
// Tiers and the choice of backend

// Counts the calls that reach it; stores like the LRU.
class CountingBackend final : public CacheBackend {
 public:
  std::optional<std::string> Get(const std::string& key) override {
    ++gets;
    return store_.Get(key);
  }
  void Put(const std::string& key, const std::string& value) override {
    ++puts;
    store_.Put(key, value);
  }
  std::string Describe() const override { return "counting"; }

  std::atomic<int> gets = 0;
  std::atomic<int> puts = 0;

 private:
  MemoryLruCache store_{64};
};

TEST(TieredCache, FillsTheLruFromAPersistentHit) {
  auto persistent = std::make_unique<CountingBackend>();
  CountingBackend* counter = persistent.get();
  counter->Put("k", "v");
  TieredCache cache(4, std::move(persistent));
  EXPECT_EQ(cache.Get("k"), "v");
  EXPECT_EQ(cache.Get("k"), "v");
  EXPECT_EQ(counter->gets, 1);  // the second read was served by the LRU
}

TEST(TieredCache, AnswersFromMemoryWithoutReachingThePersistentBackend) {
  auto persistent = std::make_unique<CountingBackend>();
  CountingBackend* counter = persistent.get();
  counter->Put("on disk only", "v");
  TieredCache cache(4, std::move(persistent));
  EXPECT_EQ(cache.GetIfInMemory("on disk only"), std::nullopt);
  EXPECT_EQ(counter->gets, 0);  // a gRPC thread never waits on the disk
  EXPECT_EQ(cache.Get("on disk only"), "v");
  EXPECT_EQ(cache.GetIfInMemory("on disk only"), "v");  // the read filled the LRU
  EXPECT_EQ(counter->gets, 1);
}

TEST(TieredCache, WritesThroughToThePersistentBackend) {
  auto persistent = std::make_unique<CountingBackend>();
  CountingBackend* counter = persistent.get();
  TieredCache cache(4, std::move(persistent));
  cache.Put("k", "v");
  EXPECT_EQ(counter->puts, 1);
  EXPECT_EQ(cache.Get("k"), "v");
  EXPECT_EQ(counter->gets, 0);
  EXPECT_EQ(cache.Describe(), "counting (lru 4)");
}

// Points XDG_CACHE_HOME somewhere for one test (each test runs in its own process
// under ctest, but restore it anyway for direct runs of the whole binary).
class ScopedCacheHome {
 public:
  explicit ScopedCacheHome(const fs::path& home) {
    if (const char* old = std::getenv("XDG_CACHE_HOME")) old_ = old;
    ::setenv("XDG_CACHE_HOME", home.c_str(), 1);
  }
  ~ScopedCacheHome() {
    if (old_) {
      ::setenv("XDG_CACHE_HOME", old_->c_str(), 1);
    } else {
      ::unsetenv("XDG_CACHE_HOME");
    }
  }

 private:
  std::optional<std::string> old_;
};

TEST(DefaultCachePath, LiesUnderXdgCacheHome) {
  TempDir dir;
  const ScopedCacheHome home(dir.path());
  EXPECT_EQ(DefaultCachePath(), (dir.path() / "gearrattle" / "steady.sqlite").string());
}

TEST(DefaultCachePath, IgnoresARelativeXdgCacheHome) {
  const ScopedCacheHome home("relative/dir");
  EXPECT_THAT(DefaultCachePath(), Not(HasSubstr("relative")));
  EXPECT_TRUE(fs::path(DefaultCachePath()).is_absolute());
}

// Sets (or, for nullptr, unsets) one environment variable for a scope.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnvironment() {
    if (old_) {
      ::setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ScopedEnvironment(const ScopedEnvironment&) = delete;
  ScopedEnvironment& operator=(const ScopedEnvironment&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

// `gearrattle-server --help` shows the default path, so this must not throw (the
// throwing temp_directory_path() does for a TMPDIR that does not exist).
TEST(DefaultCachePath, FallsBackToTmpWithoutAHomeAndWithAMissingTmpdir) {
  const ScopedEnvironment xdg("XDG_CACHE_HOME", nullptr);
  const ScopedEnvironment home("HOME", nullptr);
  const ScopedEnvironment tmpdir("TMPDIR", "/nonexistent/gearrattle-cache-test");
  std::string path;
  ASSERT_NO_THROW(path = DefaultCachePath());
  EXPECT_EQ(path, "/tmp/gearrattle/steady.sqlite");
}

TEST(MakeCacheBackend, RejectsAnUnknownSpecNamingIt) {
  try {
    MakeCacheBackend("memcached://localhost", 16);
    FAIL() << "an unknown spec was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("memcached://localhost"));
    EXPECT_THAT(e.what(), HasSubstr("sqlite:PATH"));
  }
}

TEST(MakeCacheBackend, RejectsSqliteWithoutAPath) {
  EXPECT_THROW(MakeCacheBackend("sqlite:", 16), std::invalid_argument);
}

TEST(MakeCacheBackend, MakesANoneCacheThatStoresNothing) {
  auto cache = MakeCacheBackend("none", 16);
  cache->Put("k", "v");
  EXPECT_EQ(cache->Get("k"), std::nullopt);
  EXPECT_EQ(cache->Describe(), "none");
}

TEST(MakeCacheBackend, MakesAMemoryCache) {
  auto cache = MakeCacheBackend("memory", 16);
  cache->Put("k", "v");
  EXPECT_EQ(cache->Get("k"), "v");
  EXPECT_EQ(cache->Describe(), "memory(lru 16)");
}

TEST(MakeCacheBackend, MakesASqliteCacheBehindAnLru) {
  TempDir dir;
  const fs::path file = dir.path() / "steady.sqlite";
  auto cache = MakeCacheBackend("sqlite:" + file.string(), 16);
  EXPECT_EQ(cache->Describe(), "sqlite:" + file.string() + " (lru 16)");
  cache->Put("k", "v");
  EXPECT_EQ(MakeCacheBackend("sqlite:" + file.string(), 16)->Get("k"), "v");
}

TEST(MakeCacheBackend, UsesTheDefaultPathForAnEmptySpec) {
  TempDir dir;
  const ScopedCacheHome home(dir.path());
  auto cache = MakeCacheBackend("", 16);
  EXPECT_EQ(cache->Describe(), "sqlite:" + DefaultCachePath() + " (lru 16)");
  EXPECT_TRUE(fs::exists(DefaultCachePath()));
}

// Both paths fail even for root: /proc refuses new directories, and nothing can be
// created below a regular file.
TEST(MakeCacheBackend, FallsBackToMemoryWhenTheFileCannotBeCreated) {
  TempDir dir;
  std::ofstream(dir.path() / "plain-file") << "not a directory";
  for (const fs::path& file :
       {fs::path("/proc/gearrattle/x.sqlite"), dir.path() / "plain-file" / "x.sqlite"}) {
    std::unique_ptr<CacheBackend> cache;
    ASSERT_NO_THROW(cache = MakeCacheBackend("sqlite:" + file.string(), 16));
    EXPECT_THAT(cache->Describe(), HasSubstr("memory(lru 16) instead of sqlite:" +
                                             file.string()));
    EXPECT_EQ(cache->Get("k"), std::nullopt);
    cache->Put("k", "v");
    EXPECT_EQ(cache->Get("k"), "v");
  }
}

// ---------------------------------------------------------------------------------------
// Single flight

// Long enough that every thread asks while the first is still computing, even on a
// loaded two-core machine; the start latch makes them ask at once.
constexpr auto kComputeTime = std::chrono::milliseconds(50);
constexpr int kCallers = 8;

TEST(SingleFlightCache, ComputesOnceForConcurrentCallersOfAKey) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  std::atomic<int> computations = 0;
  std::latch start(kCallers);
  std::vector<CachedValue> results(kCallers);
  std::vector<std::thread> threads;
  for (int i = 0; i < kCallers; ++i) {
    threads.emplace_back([&, i] {
      start.arrive_and_wait();
      results[i] = cache.GetOrCompute("k", [&] {
        ++computations;
        std::this_thread::sleep_for(kComputeTime);
        return SingleFlightCache::Computed{"the value", true};
      });
    });
  }
  for (auto& thread : threads) thread.join();

  EXPECT_EQ(computations, 1);
  int computed = 0;
  for (const CachedValue& result : results) {
    EXPECT_EQ(result.value, "the value");
    EXPECT_EQ(result.computed + result.shared + result.cache_hit, 1);
    computed += result.computed;
  }
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(backend.Get("k"), "the value");
}

TEST(SingleFlightCache, ServesAStoredValueWithoutComputing) {
  MemoryLruCache backend(16);
  backend.Put("k", "stored");
  SingleFlightCache cache(&backend);
  const CachedValue result = cache.GetOrCompute("k", []() -> SingleFlightCache::Computed {
    throw std::logic_error("must not compute");
  });
  EXPECT_EQ(result.value, "stored");
  EXPECT_TRUE(result.cache_hit);
  EXPECT_FALSE(result.computed);
  EXPECT_FALSE(result.shared);
}

TEST(SingleFlightCache, StoresACacheableResultForLaterCalls) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  int computations = 0;
  const auto compute = [&] {
    ++computations;
    return SingleFlightCache::Computed{"v", true};
  };
  EXPECT_TRUE(cache.GetOrCompute("k", compute).computed);
  EXPECT_TRUE(cache.GetOrCompute("k", compute).cache_hit);
  EXPECT_EQ(computations, 1);
}

TEST(SingleFlightCache, DoesNotStoreANonCacheableResult) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  int computations = 0;
  const auto compute = [&] {
    ++computations;
    return SingleFlightCache::Computed{"not converged", false};
  };
  const CachedValue first = cache.GetOrCompute("k", compute);
  EXPECT_EQ(first.value, "not converged");
  EXPECT_TRUE(first.computed);
  EXPECT_EQ(backend.Get("k"), std::nullopt);
  EXPECT_TRUE(cache.GetOrCompute("k", compute).computed);
  EXPECT_EQ(computations, 2);
}

TEST(SingleFlightCache, PassesAnExceptionToEveryWaiterAndRecomputesOnTheNextCall) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  std::atomic<int> computations = 0;
  std::atomic<int> failures = 0;
  std::latch start(kCallers);
  std::vector<std::thread> threads;
  for (int i = 0; i < kCallers; ++i) {
    threads.emplace_back([&] {
      start.arrive_and_wait();
      try {
        cache.GetOrCompute("k", [&]() -> SingleFlightCache::Computed {
          ++computations;
          std::this_thread::sleep_for(kComputeTime);
          throw std::runtime_error("solver exploded");
        });
      } catch (const std::runtime_error& e) {
        if (std::string(e.what()) == "solver exploded") ++failures;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(computations, 1);
  EXPECT_EQ(failures, kCallers);

  const CachedValue retry = cache.GetOrCompute("k", [&] {
    ++computations;
    return SingleFlightCache::Computed{"fine now", true};
  });
  EXPECT_TRUE(retry.computed);
  EXPECT_EQ(retry.value, "fine now");
  EXPECT_EQ(computations, 2);
}

// Each computation waits until the other has started: serialized computations would
// time out instead.
TEST(SingleFlightCache, ComputesDifferentKeysConcurrently) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  std::promise<void> a_started;
  std::promise<void> b_started;
  std::shared_future<void> a_started_future = a_started.get_future().share();
  std::shared_future<void> b_started_future = b_started.get_future().share();
  constexpr auto kPatience = std::chrono::seconds(10);
  auto a = std::async(std::launch::async, [&] {
    return cache.GetOrCompute("a", [&] {
      a_started.set_value();
      const bool other = b_started_future.wait_for(kPatience) == std::future_status::ready;
      return SingleFlightCache::Computed{other ? "overlapped" : "alone", true};
    });
  });
  auto b = std::async(std::launch::async, [&] {
    return cache.GetOrCompute("b", [&] {
      b_started.set_value();
      const bool other = a_started_future.wait_for(kPatience) == std::future_status::ready;
      return SingleFlightCache::Computed{other ? "overlapped" : "alone", true};
    });
  });
  EXPECT_EQ(a.get().value, "overlapped");
  EXPECT_EQ(b.get().value, "overlapped");
}

// The owner computes until the test lets it finish; the waiter's token fires meanwhile.
TEST(SingleFlightCache, AWaiterWhoseTokenFiresReturnsAtOnceWhileTheOwnerComputesOn) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  std::promise<void> owner_started;
  std::promise<void> owner_may_finish;
  std::shared_future<void> may_finish = owner_may_finish.get_future().share();
  auto owner = std::async(std::launch::async, [&] {
    return cache.GetOrCompute("k", [&] {
      owner_started.set_value();
      may_finish.wait_for(std::chrono::seconds(10));  // bounded if the test fails early
      return SingleFlightCache::Computed{"the owner's value", true};
    });
  });
  owner_started.get_future().wait();

  core::CancellationToken token;
  std::atomic<bool> waiter_computed = false;
  auto waiter = std::async(std::launch::async, [&] {
    return cache.GetOrCompute(
        "k",
        [&] {
          waiter_computed = true;
          return SingleFlightCache::Computed{"the waiter's value", true};
        },
        &token);
  });
  EXPECT_EQ(waiter.wait_for(std::chrono::milliseconds(100)), std::future_status::timeout)
      << "the waiter did not wait for the owner";
  token.Cancel();
  // It polls every 10 ms or so; a second leaves room for a loaded machine.
  const bool returned = waiter.wait_for(std::chrono::seconds(1)) == std::future_status::ready;
  EXPECT_TRUE(returned) << "the waiter ignored its token";
  EXPECT_EQ(owner.wait_for(std::chrono::seconds(0)), std::future_status::timeout)
      << "the owner stopped computing";
  owner_may_finish.set_value();

  const CachedValue waited = waiter.get();
  EXPECT_TRUE(waited.cancelled);
  EXPECT_FALSE(waited.shared || waited.computed || waited.cache_hit);
  EXPECT_TRUE(waited.value.empty());
  EXPECT_FALSE(waiter_computed);
  const CachedValue owned = owner.get();
  EXPECT_TRUE(owned.computed);
  EXPECT_FALSE(owned.cancelled);
  EXPECT_EQ(owned.value, "the owner's value");
  EXPECT_EQ(backend.Get("k"), "the owner's value");
}

TEST(SingleFlightCache, AnOwnerIgnoresItsTokenUnlessItsComputationPollsIt) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  core::CancellationToken token;
  token.Cancel();
  const CachedValue result = cache.GetOrCompute(
      "k", [] { return SingleFlightCache::Computed{"v", true}; }, &token);
  EXPECT_TRUE(result.computed);
  EXPECT_FALSE(result.cancelled);
  EXPECT_EQ(result.value, "v");
}

// A non-cacheable result (say the owner's request was cancelled) may be worthless to a
// waiter, which then calls again: that call must compute anew, never find the finished
// flight once more. A race, so several rounds of several waiters; each round is one
// kComputeTime.
TEST(SingleFlightCache, AWaiterCallingAgainAfterANonCacheableResultGetsAFreshComputation) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  constexpr int kRounds = 20;
  std::atomic<int> stale = 0;
  std::atomic<int> retries = 0;
  for (int round = 0; round < kRounds; ++round) {
    const std::string key = "k" + std::to_string(round);
    std::latch start(kCallers);
    std::vector<std::thread> threads;
    for (int i = 0; i < kCallers; ++i) {
      threads.emplace_back([&] {
        start.arrive_and_wait();
        const CachedValue first = cache.GetOrCompute(key, [] {
          std::this_thread::sleep_for(kComputeTime);
          return SingleFlightCache::Computed{"cancelled", false};
        });
        if (!first.shared) return;
        ++retries;
        const CachedValue again = cache.GetOrCompute(
            key, [] { return SingleFlightCache::Computed{"fresh", true}; });
        if (again.value != "fresh") ++stale;
      });
    }
    for (auto& thread : threads) thread.join();
  }
  EXPECT_GT(retries, 0);
  EXPECT_EQ(stale, 0) << "of " << retries << " calls again";
}

TEST(SingleFlightCache, PutStoresInTheBackend) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  cache.Put("k", "old");
  cache.Put("k", "new");
  EXPECT_EQ(backend.Get("k"), "new");
}

// ---------------------------------------------------------------------------------------
// Steady states through single flight (src/steady_cache)

core::Model ConvergingModel() {
  core::LoadingSpec loading;
  loading.load_ratio = core::kDefaultLoadRatio;
  return core::ResolveModel(core::GearPairSpec{}, loading, core::DampingLaw::kNonlinear).model;
}

TEST(SolveSteadyStateCached, ReplacesAnEntryThatDoesNotParseWithTheComputedResult) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  const core::Model model = ConvergingModel();
  core::SteadyStateOptions options;
  options.samples_per_period = 64;
  const std::string key = SteadyKey(model, options);
  const std::string garbage = "\xff\xff\xff\xff";  // not a SteadyValue
  ASSERT_FALSE(SteadyValue::Decode(garbage).has_value());
  backend.Put(key, garbage);
  ServerMetrics metrics;

  const SteadyLookup first = SolveSteadyStateCached(&cache, key, model, options, nullptr, &metrics);
  EXPECT_EQ(first.result.outcome(), v1::STEADY_OUTCOME_CONVERGED);
  EXPECT_FALSE(first.cache_hit);
  const std::optional<std::string> stored = backend.Get(key);
  ASSERT_TRUE(stored.has_value());
  const std::optional<SteadyValue> value = SteadyValue::Decode(*stored);
  ASSERT_TRUE(value.has_value());
  v1::SteadyResult parsed;
  ASSERT_TRUE(value->ParseResult(&parsed));
  EXPECT_EQ(parsed.outcome(), v1::STEADY_OUTCOME_CONVERGED);

  const SteadyLookup second = SolveSteadyStateCached(&cache, key, model, options, nullptr, &metrics);
  EXPECT_TRUE(second.cache_hit);
  EXPECT_EQ(second.result.periods_to_converge(), first.result.periods_to_converge());
}

// Undamped and started off the orbit: it never repeats, so only the owner's token (or a
// million periods) ends it.
core::Model NeverConvergingModel() {
  core::GearPairSpec gear_pair;
  gear_pair.damping_ratio = 0.0;
  core::LoadingSpec loading;
  loading.load_ratio = core::kDefaultLoadRatio;
  return core::ResolveModel(gear_pair, loading, core::DampingLaw::kNonlinear).model;
}

TEST(SolveSteadyStateCached, AJoinerWhoseTokenFiresIsCancelledAtOnceAndTheOwnerComputesOn) {
  MemoryLruCache backend(16);
  SingleFlightCache cache(&backend);
  const core::Model model = NeverConvergingModel();
  core::SteadyStateOptions options;
  options.max_periods = 1'000'000;
  options.samples_per_period = 64;
  options.initial_state = {10e-6, 0.0};
  const std::string key = SteadyKey(model, options);
  ServerMetrics metrics;

  core::CancellationToken owner_token;
  auto owner = std::async(std::launch::async, [&] {
    return SolveSteadyStateCached(&cache, key, model, options, &owner_token, &metrics);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the owner takes the key
  core::CancellationToken joiner_token;
  auto joiner = std::async(std::launch::async, [&] {
    return SolveSteadyStateCached(&cache, key, model, options, &joiner_token, &metrics);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  joiner_token.Cancel();
  const bool returned = joiner.wait_for(std::chrono::seconds(1)) == std::future_status::ready;
  EXPECT_TRUE(returned) << "the joiner waited for the owner";
  EXPECT_EQ(owner.wait_for(std::chrono::seconds(0)), std::future_status::timeout)
      << "the owner stopped computing";
  owner_token.Cancel();

  const SteadyLookup joined = joiner.get();
  EXPECT_EQ(joined.result.outcome(), v1::STEADY_OUTCOME_CANCELLED);
  EXPECT_TRUE(joined.shared);
  EXPECT_FALSE(joined.cache_hit);
  EXPECT_EQ(owner.get().result.outcome(), v1::STEADY_OUTCOME_CANCELLED);
  EXPECT_EQ(backend.Get(key), std::nullopt);
}

TEST(SingleFlightCache, RejectsANullBackend) {
  EXPECT_THROW(SingleFlightCache(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace gearrattle::server

namespace gearrattle::server {
namespace {

// The averaging options change what a result holds when the motion does not repeat (and
// always, for the averaged basis): each one separates the key.
TEST(SteadyStateCacheKey, DiffersForEachAveragingOption) {
  const core::Model model = DefaultModel();
  const std::string key = SteadyStateCacheKey(model, {}, "");
  core::SteadyStateOptions changed[3];
  changed[0].basis = core::MetricsBasis::kAveraged;
  changed[1].average_periods = 2000;
  changed[2].average_transient_periods = 10;
  for (const core::SteadyStateOptions& options : changed) {
    EXPECT_NE(SteadyStateCacheKey(model, options, ""), key);
  }
}

}  // namespace
}  // namespace gearrattle::server
