// Test data for the log readers and `identify`: a ULog writer, and a simulated
// closed-loop chirp experiment logged as PX4 logs it (tests and benchmarks).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lft/discretize.h"

namespace hinfdob::testing {

class UlogWriter {
 public:
  explicit UlogWriter(uint8_t version = 1) : b_{'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, version} {
    Put<uint64_t>(123456);
  }
  template <class T>
  void Put(T v) {
    Append(b_, v);
  }
  void Message(char type, const std::vector<uint8_t>& payload) {
    Put<uint16_t>(static_cast<uint16_t>(payload.size()));
    b_.push_back(static_cast<uint8_t>(type));
    b_.insert(b_.end(), payload.begin(), payload.end());
  }
  static std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }
  template <class T>
  static void Append(std::vector<uint8_t>& p, T v) {
    const size_t at = p.size();
    p.resize(at + sizeof v);
    std::memcpy(p.data() + at, &v, sizeof v);
  }
  std::vector<uint8_t>& bytes() { return b_; }

 private:
  std::vector<uint8_t> b_;
};

inline std::vector<uint8_t> Flags(uint64_t appended = 0) {
  std::vector<uint8_t> p(40, 0);
  if (appended) {
    p[8] = 1;  // incompat: DATA_APPENDED
    std::memcpy(&p[16], &appended, 8);
  }
  return p;
}


// A closed-loop chirp experiment on a known plant (the ZOH of K e^{-s tau} /
// (s (T s + 1)), PID in the loop, a log chirp injected at the plant input,
// measurement noise), logged as PX4 logs it: the command at 250 Hz, the
// velocity at 100 Hz.
struct ChirpLog {
  std::vector<double> t_cmd, cmd, chirp, t_vel, vel;
};
inline ChirpLog SimulateChirp(double K, double T, double tau, double seconds) {
  const double ts = 0.004;  // the loop, and the command's rate
  lft::Zpk z;
  z.Ts = 1.0;
  z.gain = K / T;
  z.poles = {lft::Complex(0.0, 0.0), lft::Complex(-1.0 / T, 0.0)};
  const lft::StateSpace G = lft::DiscretizeZoh(lft::ContinuousFromZpk(z), ts, tau);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.002);
  const double kp = 0.12, ki = 0.027, kd = 0.013, f0 = 0.1, f1 = 10.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(G.order());
  double I = 0, e1 = 0;
  ChirpLog l;
  for (size_t k = 0; k < static_cast<size_t>(seconds / ts); ++k) {
    const double t = k * ts;
    const double r = 0.05 * std::sin(2 * M_PI * f0 * seconds / std::log(f1 / f0) * (std::pow(f1 / f0, t / seconds) - 1));
    const double y = (G.C * x)(0) + noise(rng), e = -y;
    I += ki * ts * e;
    const double u = kp * e + I + kd * (e - e1) / ts + r;
    e1 = e;
    x = (G.A * x + G.B * u).eval();
    l.t_cmd.push_back(t), l.cmd.push_back(u), l.chirp.push_back(r);
    if (k % 5 == 0 || k % 5 == 2) l.t_vel.push_back(t), l.vel.push_back(y);  // 100 Hz, jittered by a sample
  }
  return l;
}

inline std::vector<uint8_t> ChirpUlog(const ChirpLog& c) {
  UlogWriter w;
  w.Message('B', Flags());
  w.Message('F', UlogWriter::Bytes("vehicle_thrust_setpoint:uint64_t timestamp;float[3] xyz;float chirp;"));
  w.Message('F', UlogWriter::Bytes("vehicle_local_position:uint64_t timestamp;float vx;float vy;"));
  for (const auto& [id, name] : {std::pair<uint16_t, std::string>{0, "vehicle_thrust_setpoint"}, {1, "vehicle_local_position"}}) {
    std::vector<uint8_t> a{0};
    UlogWriter::Append<uint16_t>(a, id);
    a.insert(a.end(), name.begin(), name.end());
    w.Message('A', a);
  }
  size_t j = 0;
  for (size_t k = 0; k < c.t_cmd.size(); ++k) {
    std::vector<uint8_t> d;
    UlogWriter::Append<uint16_t>(d, 0);
    UlogWriter::Append<uint64_t>(d, static_cast<uint64_t>(std::llround(c.t_cmd[k] * 1e6)));
    for (float v : {static_cast<float>(c.cmd[k]), 0.0f, 0.0f, static_cast<float>(c.chirp[k])}) UlogWriter::Append<float>(d, v);
    w.Message('D', d);
    while (j < c.t_vel.size() && c.t_vel[j] <= c.t_cmd[k]) {
      std::vector<uint8_t> v;
      UlogWriter::Append<uint16_t>(v, 1);
      UlogWriter::Append<uint64_t>(v, static_cast<uint64_t>(std::llround(c.t_vel[j] * 1e6)));
      UlogWriter::Append<float>(v, static_cast<float>(c.vel[j]));
      UlogWriter::Append<float>(v, 0.0f);
      w.Message('D', v);
      ++j;
    }
  }
  return w.bytes();
}

}  // namespace hinfdob::testing
