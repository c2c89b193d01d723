// Small enums shared by the whole library, with ToString/FromString helpers.
#pragma once

#include <optional>
#include <string_view>

namespace gearrattle::core {

// Which damping law the mesh uses (paper, eq. 7).
enum class DampingLaw {
  kNonlinear,  // GSND: the damper acts only while the teeth touch (|x| >= b).
  kLinear,     // GSLD: the classical model, damping everywhere.
};

// Where the dynamic transmission error x sits relative to the backlash.
enum class Region {
  kDrivenContact = -1,  // x <= -b: teeth touch on the driven (coast) side.
  kFreeFlight = 0,      // |x| < b: teeth separated.
  kDrivingContact = 1,  // x >= b: teeth touch on the driving side.
};

enum class ContactSide { kDriving, kDriven };
enum class ContactTransition { kEnter, kLeave };

// Impact status of one steady orbit, exactly as defined in docs/model.md.
enum class ImpactStatus {
  kNoContact,           // never touches either side
  kNonImpact,           // never leaves contact
  kSingleSidedDriving,  // leaves contact, touches only x >= b
  kSingleSidedDriven,   // leaves contact, touches only x <= -b
  kDoubleSided,         // enters both x >= b and x <= -b
};

enum class SolverKind { kExact, kCvode };
enum class CvodeMethod { kAdams, kBdf };

std::string_view ToString(DampingLaw value);
std::string_view ToString(Region value);
std::string_view ToString(ContactSide value);
std::string_view ToString(ContactTransition value);
std::string_view ToString(ImpactStatus value);
std::string_view ToString(SolverKind value);
std::string_view ToString(CvodeMethod value);

std::optional<DampingLaw> DampingLawFromString(std::string_view text);
std::optional<ImpactStatus> ImpactStatusFromString(std::string_view text);
std::optional<SolverKind> SolverKindFromString(std::string_view text);
std::optional<CvodeMethod> CvodeMethodFromString(std::string_view text);

// +1 on the driving side, -1 on the driven side, 0 in free flight.
constexpr int SideSign(Region region) { return static_cast<int>(region); }

}  // namespace gearrattle::core
