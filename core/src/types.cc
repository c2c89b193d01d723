#include "gearrattle/types.h"

#include <array>
#include <utility>

namespace gearrattle::core {
namespace {

template <typename Enum, std::size_t N>
std::optional<Enum> Lookup(const std::array<std::pair<std::string_view, Enum>, N>& table,
                           std::string_view text) {
  for (const auto& [name, value] : table) {
    if (name == text) return value;
  }
  return std::nullopt;
}

constexpr std::array<std::pair<std::string_view, DampingLaw>, 2> kDampingLaws{{
    {"nonlinear", DampingLaw::kNonlinear}, {"linear", DampingLaw::kLinear}}};
constexpr std::array<std::pair<std::string_view, ImpactStatus>, 5> kStatuses{{
    {"no_contact", ImpactStatus::kNoContact},
    {"non_impact", ImpactStatus::kNonImpact},
    {"single_sided_driving", ImpactStatus::kSingleSidedDriving},
    {"single_sided_driven", ImpactStatus::kSingleSidedDriven},
    {"double_sided", ImpactStatus::kDoubleSided}}};
constexpr std::array<std::pair<std::string_view, SolverKind>, 2> kSolvers{{
    {"exact", SolverKind::kExact}, {"cvode", SolverKind::kCvode}}};
constexpr std::array<std::pair<std::string_view, CvodeMethod>, 2> kMethods{{
    {"adams", CvodeMethod::kAdams}, {"bdf", CvodeMethod::kBdf}}};

template <typename Enum, std::size_t N>
std::string_view Name(const std::array<std::pair<std::string_view, Enum>, N>& table,
                      Enum value) {
  for (const auto& [name, entry] : table) {
    if (entry == value) return name;
  }
  return "unknown";
}

}  // namespace

std::string_view ToString(DampingLaw value) { return Name(kDampingLaws, value); }
std::string_view ToString(ImpactStatus value) { return Name(kStatuses, value); }
std::string_view ToString(SolverKind value) { return Name(kSolvers, value); }
std::string_view ToString(CvodeMethod value) { return Name(kMethods, value); }

std::string_view ToString(Region value) {
  switch (value) {
    case Region::kDrivenContact: return "driven_contact";
    case Region::kFreeFlight: return "free_flight";
    case Region::kDrivingContact: return "driving_contact";
  }
  return "unknown";
}

std::string_view ToString(ContactSide value) {
  return value == ContactSide::kDriving ? "driving" : "driven";
}

std::string_view ToString(ContactTransition value) {
  return value == ContactTransition::kEnter ? "enter" : "leave";
}

std::optional<DampingLaw> DampingLawFromString(std::string_view text) {
  return Lookup(kDampingLaws, text);
}
std::optional<ImpactStatus> ImpactStatusFromString(std::string_view text) {
  return Lookup(kStatuses, text);
}
std::optional<SolverKind> SolverKindFromString(std::string_view text) {
  return Lookup(kSolvers, text);
}
std::optional<CvodeMethod> CvodeMethodFromString(std::string_view text) {
  return Lookup(kMethods, text);
}

}  // namespace gearrattle::core
