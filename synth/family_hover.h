// The hover-in-wind experiment across a plant family (issue 18): each
// controller runs the two wind scenarios of simulation.h on the family's corners
// and on a seeded Monte-Carlo draw of its members, both DOBs designed for the
// design plant. Members run in parallel; the results do not depend on how many
// workers ran them or in which order.
#pragma once

#include <vector>

#include "synth/robustness.h"
#include "synth/simulation.h"

namespace hinfdob::synth {

/// One controller on one member of the family.
struct MemberHover {
  FamilyMember member;
  double spectral_radius = 0.0;  ///< of the hover loop on that plant
  bool stable = false;
  StageMetrics constant, periodic;  ///< of the two scenarios; simulated only when stable
};

/// out[c][i]: controller dobs[c] (nullptr: the baseline) on members[i].
/// threads 0: all cores.
std::vector<std::vector<MemberHover>> HoverOnFamily(const DobModels& m, const std::vector<const lft::StateSpace*>& dobs,
                                                    const std::vector<FamilyMember>& members,
                                                    const SimulationOptions& o, int threads = 0);

/// The members u.monte_carlo_samples of FamilyMember::Draw (indices 0..N-1).
std::vector<FamilyMember> MonteCarloMembers(const Uncertainty& u);

/// A controller's runs summarized by the constant-wind stage's mean |error|
/// (Table I's first row): median over the stable members, the worst stable
/// member, and how many members were unstable (a controller unstable on a
/// member has no finite error there; it is counted, not ranked).
struct HoverSummary {
  int members = 0, unstable = 0;
  double median_mean_error = 0.0, worst_mean_error = 0.0;  ///< NaN when no member is stable
  int worst = -1;                                          ///< index of the worst stable member
};
HoverSummary Summarize(const std::vector<MemberHover>& runs);

}  // namespace hinfdob::synth
