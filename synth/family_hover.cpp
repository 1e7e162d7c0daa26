#include "synth/family_hover.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "lft/analysis.h"

namespace hinfdob::synth {

std::vector<std::vector<MemberHover>> HoverOnFamily(const DobModels& m, const std::vector<const lft::StateSpace*>& dobs,
                                                    const std::vector<FamilyMember>& members,
                                                    const SimulationOptions& o, int threads) {
  std::vector<std::vector<MemberHover>> out(dobs.size(), std::vector<MemberHover>(members.size()));
  const std::vector<Scenario> wind = WindScenarios(o, m.plant.Ts);
  auto run = [&](size_t i) {
    DobModels truth = m;
    truth.plant = members[i].Apply(m.plant);
    for (size_t c = 0; c < dobs.size(); ++c) {
      MemberHover& h = out[c][i];
      h.member = members[i];
      h.spectral_radius = lft::SpectralRadius(HoverLoop(truth, dobs[c], o.position_gain));
      h.stable = h.spectral_radius < 1.0;
      if (!h.stable) continue;
      for (const Scenario& s : wind) {
        const Trace tr = SimulateHover(truth, dobs[c], o.position_gain, s.d, s.n, o.actuator_limit);
        (s.name == "constant" ? h.constant : h.periodic) = Stage(tr, m.plant.Ts, s.wind_on_s, s.wind_off_s, o);
      }
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const size_t nw = std::max<size_t>(1, std::min<size_t>(threads > 0 ? threads : hw, members.size()));
  std::atomic<size_t> next{0};
  // The first exception of any worker is rethrown here, after all have joined
  // (an exception leaving a std::thread's function would terminate the program).
  std::mutex failure_mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (size_t i; (i = next++) < members.size();) {
      try {
        run(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = members.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t w = 1; w < nw; ++w) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return out;
}

std::vector<FamilyMember> MonteCarloMembers(const Uncertainty& u) {
  std::vector<FamilyMember> v;
  for (int i = 0; i < u.monte_carlo_samples; ++i) v.push_back(FamilyMember::Draw(u, static_cast<unsigned long long>(i)));
  return v;
}

HoverSummary Summarize(const std::vector<MemberHover>& runs) {
  HoverSummary s;
  s.members = static_cast<int>(runs.size());
  std::vector<double> errors;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].stable) {
      ++s.unstable;
      continue;
    }
    const double e = runs[i].constant.mean_abs_error;
    errors.push_back(e);
    if (s.worst < 0 || e > s.worst_mean_error) s.worst = static_cast<int>(i), s.worst_mean_error = e;
  }
  if (errors.empty()) {
    s.median_mean_error = s.worst_mean_error = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  std::sort(errors.begin(), errors.end());
  const size_t n = errors.size();
  s.median_mean_error = n % 2 ? errors[n / 2] : 0.5 * (errors[n / 2 - 1] + errors[n / 2]);
  return s;
}

}  // namespace hinfdob::synth
