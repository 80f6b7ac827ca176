#pragma once
/// Compile-time composition of the contact sub-models (style.md 4, LIGGGHTS GranStyle, MercuryDPM
/// Species): one fixed order, written once: normal -> damping -> cohesion -> tangential (its limit
/// uses the normal force) -> rolling. The runtime choice is LawId in the pair table, dispatched by
/// evaluateContact() with a switch (no virtual calls in the per-contact loop).
#include "models/cohesion_jkr.hpp"
#include "models/contact_types.hpp"
#include "models/normal_hertz.hpp"
#include "models/rolling_cdt.hpp"
#include "models/rolling_epsd.hpp"
#include "models/tangential_mindlin.hpp"

namespace dem::models {

/// No cohesion (null object).
struct NoCohesion {
  static constexpr bool cBeyondTouch = false;
  static void apply(const PairParams&, const ContactInput&, ContactHistory&, ContactOutput&) {}
};

/// EDEM JKR cohesion (physics.md 2; kernels in cohesion_jkr.hpp). Replaces the elastic normal
/// force by F_JKR(a(delta)); damping and tangential stiffness stay those of Hertz at max(delta, 0)
/// (EDEM: "the same as Hertz-Mindlin (no slip)"); the Coulomb limit and the rolling torque use
/// the repulsive part F_rep = 4 E* a^3 / (3 R*). The caller has already decided that the pair
/// interacts (jkrInteraction() below), so `touching` is true here.
struct JkrCohesion {
  static constexpr bool cBeyondTouch = true;
  [[gnu::always_inline]] static inline void apply(const PairParams& p, const ContactInput& in, ContactHistory& h, ContactOutput& out) {
    const JkrParams jp{p.gamma, p.eStar, in.rStar};
    const double a = jkrContactRadius(in.delta, jp, h.jkrRadius);  // warm: last step's radius
    h.jkrRadius = a;
    const double damping = out.fn - out.fnElastic;  // -c_n v_n (or clipped) from the normal model
    out.fnElastic = in.forceScale * jkrForceFromRadius(a, jp);
    out.fnLimit = in.forceScale * jkrRepulsiveForce(a, jp);
    out.fn = out.fnElastic + damping;
  }
};

/// Whether a JKR pair at overlap delta interacts this step (V1: delta >= delta_c; V2: from
/// touch until delta < delta_c); updates the `touched` flag of the history.
/// The same decision from the `touched` flag alone, without updating it (the batch's pair filter).
inline bool jkrActive(const PairParams& p, double rStar, double delta, bool touched) {
  // V1, and V2 once touched: within reach while delta >= delta_c. delta_c = -0.78 sqrt(4 pi gamma
  // a_c / E*) < 0 (0 for gamma = 0), so a touching pair is within reach without computing it (its
  // cube root): the same answer for every delta. V2 before touch: from delta >= 0.
  return delta >= 0.0 || ((!p.jkrV2 || touched) && delta >= jkrBreakOverlap(JkrParams{p.gamma, p.eStar, rStar}));
}
inline bool jkrInteraction(const PairParams& p, double rStar, double delta, ContactHistory& h) {
  const bool active = jkrActive(p, rStar, delta, h.touched != 0);
  h.touched = active ? 1 : 0;
  return active;
}

template <class Normal, class Tangential, class Cohesion, class Rolling>
struct ContactLaw {
  [[gnu::always_inline]] static inline void evaluate(const PairParams& p, const ContactInput& in, ContactHistory& h, ContactOutput& out) {
    const double vn = in.vRel.dot(in.n);
    const Vec3 vt = in.vRel - vn * in.n;
    Normal::apply(p, in, vn, out);
    Cohesion::apply(p, in, h, out);
    Tangential::apply(p, in, vt, h, out);
    Rolling::apply(p, in, h, out);
  }
};

using LawHertzNoRolling = ContactLaw<HertzNormal, MindlinTangential, NoCohesion, NoRolling>;
using LawHertzCdt = ContactLaw<HertzNormal, MindlinTangential, NoCohesion, CdtRolling>;
using LawHertzEpsd = ContactLaw<HertzNormal, MindlinTangential, NoCohesion, EpsdRolling>;
using LawJkrNoRolling = ContactLaw<HertzNormal, MindlinTangential, JkrCohesion, NoRolling>;
using LawJkrCdt = ContactLaw<HertzNormal, MindlinTangential, JkrCohesion, CdtRolling>;
using LawJkrEpsd = ContactLaw<HertzNormal, MindlinTangential, JkrCohesion, EpsdRolling>;

/// True for the laws whose pairs interact beyond touch (negative overlap).
inline bool isJkrLaw(LawId id) { return id == LawId::HertzJkrNoRolling || id == LawId::HertzJkrCdt || id == LawId::HertzJkrEpsd; }

/// Runtime dispatch over the law table.
[[gnu::always_inline]] inline void evaluateContact(const PairParams& p, const ContactInput& in, ContactHistory& h, ContactOutput& out) {
  switch (p.law) {
    case LawId::HertzNoRolling: LawHertzNoRolling::evaluate(p, in, h, out); break;
    case LawId::HertzCdt: LawHertzCdt::evaluate(p, in, h, out); break;
    case LawId::HertzEpsd: LawHertzEpsd::evaluate(p, in, h, out); break;
    case LawId::HertzJkrNoRolling: LawJkrNoRolling::evaluate(p, in, h, out); break;
    case LawId::HertzJkrCdt: LawJkrCdt::evaluate(p, in, h, out); break;
    case LawId::HertzJkrEpsd: LawJkrEpsd::evaluate(p, in, h, out); break;
  }
}

}  // namespace dem::models
