// A deterministic cost budget, not a timing: the work one paper steady state does is
// counted (closed-form evaluations and root searches of the exact solver, right-hand
// sides of CVODE) and held below bounds, so that a change that multiplies the cost of a
// call fails here on any machine, whatever its load. docs/performance.md ("What a steady
// state computes, pass by pass") derives the minimum the bounds refer to.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// The exact solver's counts in one configuration.
struct ExactCounts {
  std::int64_t evaluations;
  std::int64_t root_searches;
};

struct BudgetCase {
  DampingLaw law;
  double load_ratio;
  // Measured when the budget was set (issue 23, 9d22e9a; evaluations again when the
  // contact samples began to walk, when root searches stopped evaluating their root
  // twice and the exact solver began to walk its second period as the orbit, and when
  // the envelopes became an option), with the default options (2048 samples per period,
  // Floquet multipliers on). Exact: the first period from rest, then the second walked as
  // the orbit (it repeats the first: periods_to_converge 2). CVODE: 2 transient periods
  // and the metrics period.
  ExactCounts exact;                 // without the envelopes (the default)
  ExactCounts exact_with_envelopes;  // as the services solve
  std::int64_t rhs_evaluations;  // CVODE Adams at its defaults (since the variational
                                 // equations left the error test)
};

// The six cases of the paper (docs/validation.md).
constexpr BudgetCase kCases[] = {
    {DampingLaw::kNonlinear, 0.5, {1665, 109}, {5260, 566}, 36581},
    {DampingLaw::kNonlinear, 0.996, {1252, 77}, {3024, 292}, 25893},
    {DampingLaw::kNonlinear, 2.0, {360, 22}, {360, 22}, 17538},
    {DampingLaw::kLinear, 0.5, {1563, 70}, {4711, 492}, 54582},
    {DampingLaw::kLinear, 0.996, {941, 43}, {2448, 219}, 25357},
    {DampingLaw::kLinear, 2.0, {275, 16}, {275, 16}, 17367},
};

// Headroom over the counts measured: a change that leaves the algorithm as it is moves
// them by a few percent at most (another iteration count in a root search where the
// rounding differs, e.g. another compiler's contraction of a product), a change that adds
// a pass or a search per step multiplies them.
constexpr double kHeadroom = 1.25;
// The minimum docs/performance.md derives for the exact solver: the orbit's samples (the
// RMS values need them) plus 4 evaluations per root search (a Newton iteration with the
// closed form's slope to 4 ulps in time takes 3 to 5). A sample in contact walks (a few
// multiplications, SolverStatistics::walked_samples) and one in free flight is an
// evaluation; counted as one unit each, the work measured is 1.10 to 1.66 times the
// minimum (the rest: the search steps through the bounce trains and their halvings, and
// without the envelopes the cut points of the stretches whose turning points could
// matter); 2.5 is the ceiling a later feature may not lift.
constexpr double kMostOverMinimum = 2.5;

std::string Name(const BudgetCase& c) {
  return std::string(c.law == DampingLaw::kNonlinear ? "GSND" : "GSLD") + " alpha " +
         std::to_string(c.load_ratio);
}

TEST(CostBudget, ExactPaperSteadyStatesStayWithinTheirEvaluationBudget) {
  for (const BudgetCase& c : kCases) {
    for (const bool envelopes : {false, true}) {
      SCOPED_TRACE(Name(c) + (envelopes ? " with envelopes" : ""));
      const ExactCounts& budget = envelopes ? c.exact_with_envelopes : c.exact;
      const Model model = testing::PaperModel(c.load_ratio, c.law);
      SteadyStateOptions options;
      options.compute_envelopes = envelopes;
      const SteadyStateResult r = SolveSteadyState(model, options);
      ASSERT_TRUE(r.converged()) << r.BriefReport();
      const SolverStatistics& s = r.statistics;
      const long long samples = static_cast<long long>(r.multiplicity) * options.samples_per_period;
      const long long minimum = samples + 4 * s.root_searches;
      EXPECT_LE(static_cast<double>(s.evaluations),
                kHeadroom * static_cast<double>(budget.evaluations));
      EXPECT_LE(static_cast<double>(s.root_searches),
                kHeadroom * static_cast<double>(budget.root_searches));
      const double work = static_cast<double>(s.evaluations + s.walked_samples);
      EXPECT_LE(work, kMostOverMinimum * static_cast<double>(minimum));
      // The first period from rest and the second, walked as the orbit and kept: a forecast
      // that stopped hitting would walk a third (7,276 evaluations for GSND 0.5 then).
      EXPECT_EQ(r.periods_to_converge, 2);
      // Only the orbit's samples walk (a plain period takes none), each at most once.
      EXPECT_GT(s.walked_samples, 0);
      EXPECT_LE(s.walked_samples, samples);
      std::printf("[ measured ] %-18s %s evaluations %lld, walked samples %lld, root searches "
                  "%lld, segments %lld, periods %d, minimum %lld, ratio %.2f\n",
                  Name(c).c_str(), envelopes ? "with envelopes" : "              ",
                  static_cast<long long>(s.evaluations),
                  static_cast<long long>(s.walked_samples), static_cast<long long>(s.root_searches),
                  static_cast<long long>(s.segments), r.periods_to_converge, minimum,
                  work / static_cast<double>(minimum));
    }
  }
}

TEST(CostBudget, CvodePaperSteadyStatesStayWithinTheirRightHandSideBudget) {
  for (const BudgetCase& c : kCases) {
    SCOPED_TRACE(Name(c));
    const Model model = testing::PaperModel(c.load_ratio, c.law);
    SteadyStateOptions options;
    options.solver.kind = SolverKind::kCvode;
    const SteadyStateResult r = SolveSteadyState(model, options);
    ASSERT_TRUE(r.converged()) << r.BriefReport();
    EXPECT_LE(static_cast<double>(r.statistics.rhs_evaluations),
              kHeadroom * static_cast<double>(c.rhs_evaluations));
    std::printf("[ measured ] %-18s rhs %lld, steps %lld, periods %d\n", Name(c).c_str(),
                static_cast<long long>(r.statistics.rhs_evaluations),
                static_cast<long long>(r.statistics.steps), r.periods_to_converge);
  }
}

}  // namespace
}  // namespace gearrattle::core
