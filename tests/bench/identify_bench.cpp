// make bench (third part): `hinfdob identify` on a 10-minute closed-loop chirp
// log at 250 Hz (the command at 250 Hz, the velocity at 100 Hz, as PX4 logs
// them), parse included, median of 5 runs of the CLI. Target: under 2 s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "chirp_log.h"

int main() {
  using namespace hinfdob::testing;
  const std::string dir = std::filesystem::temp_directory_path().string() + "/hinfdob_identify_bench";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const ChirpLog c = SimulateChirp(15.0, 0.05, 0.005, 600.0);
  const std::vector<uint8_t> b = ChirpUlog(c);
  std::ofstream(dir + "/log.ulg", std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<long>(b.size()));
  std::vector<double> t;
  for (int k = 0; k < 5; ++k) {
    const std::string out = dir + "/out" + std::to_string(k);
    const std::string cmd = std::string(HINFDOB_BINARY) + " identify " + dir + "/log.ulg --input vehicle_thrust_setpoint.xyz[0]"
                            " --output vehicle_local_position.vx --excitation vehicle_thrust_setpoint.chirp --sample-time 0.004"
                            " --out " + out + " > /dev/null";
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "identify failed\n");
      return 1;
    }
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  std::printf("identify: 10-minute log at 250 Hz (%zu command and %zu velocity records, %.1f MB): median %.3f s "
              "(min %.3f, max %.3f) of 5 runs, parse included; target < 2 s\n",
              c.t_cmd.size(), c.t_vel.size(), b.size() / 1e6, t[2], t[0], t[4]);
  std::filesystem::remove_all(dir);
  return 0;
}
