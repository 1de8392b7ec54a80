// Model D against LAMMPS (issue 5), tapsim's half: builds the settled
// paper-D bed, writes it for LAMMPS, and runs the comparison protocol with
// DemEngine, timing only the stepping. bench/compare-lammps runs this, then
// LAMMPS on bench/lammps/model_d_tap.in, and compares.
//
//   tapsim_compare_model_d --out=DIR [--settle=20000] [--tap=150000]
//       [--gamma=5] [--sample=100] [--state=FILE] [--mu=MU]
//
// The bed: paper-D (512 disks, W = 12.39, soft walls), Prepare and two taps
// at Gamma 5, seed 0 (bench/model_d_bench.cc's SettledModel). Its positions
// start a fresh engine at rest with no spring history, which LAMMPS can
// reproduce exactly from a data file. The protocol, the same in both codes:
//   1. --settle steps with the container at rest;
//   2. one tap at Gamma: the container's half sine z0 sin(omega t) for the
//      pulse_steps = floor(pi / omega / dt) steps GranularDynamicsModel::Run
//      takes, then at rest, --tap steps in all.
// tapsim moves its walls (lab frame); LAMMPS applies the tap in the
// container's frame (see the .in file). Every --sample steps both record the
// lab-frame centre-of-mass height (mean height of the disks: all have mass
// 1); the maximum over the tap is the flight's peak.
//
// Writes DIR/bed.data (LAMMPS data file, atom_style sphere) and
// DIR/params.in (LAMMPS variables: the step counts, omega, z0, Gamma, the
// contact law); prints "key: value" lines on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/sweep/presets.h"

namespace tapsim::sim {
namespace {

using granular_dynamics::DemEngine;
using granular_dynamics::DemParams;

constexpr double kPi = 3.14159265358979323846;

struct Options {
  std::string out;
  int64_t settle = 20000;
  int64_t tap = 150000;
  double gamma = 5.0;
  int64_t sample = 100;
  // Friction coefficient of the compared run (< 0: the model's). mu = 0
  // makes both codes' contact laws identical (they differ only in the
  // tangential force), which isolates the frame change in a validation.
  double mu = -1.0;
  // A SaveState of the settled model: read if it exists, else written (so
  // profiling runs can skip building the bed).
  std::string state;
};

[[noreturn]] void Usage(absl::string_view why) {
  std::cerr << "tapsim_compare_model_d: " << why
            << "\nusage: tapsim_compare_model_d --out=DIR [--settle=N] [--tap=N] [--gamma=G] "
               "[--sample=N] [--state=FILE] [--mu=MU]\n";
  std::exit(2);
}

Options ParseOptions(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const absl::string_view arg = argv[a];
    const size_t eq = arg.find('=');
    if (arg.substr(0, 2) != "--" || eq == absl::string_view::npos) Usage(absl::StrCat("bad ", arg));
    const absl::string_view key = arg.substr(2, eq - 2), value = arg.substr(eq + 1);
    bool ok = true;
    if (key == "out") {
      o.out = std::string(value);
    } else if (key == "settle") {
      ok = absl::SimpleAtoi(value, &o.settle) && o.settle >= 0;
    } else if (key == "tap") {
      ok = absl::SimpleAtoi(value, &o.tap) && o.tap >= 1;
    } else if (key == "gamma") {
      ok = absl::SimpleAtod(value, &o.gamma) && o.gamma > 0;
    } else if (key == "state") {
      o.state = std::string(value);
    } else if (key == "mu") {
      ok = absl::SimpleAtod(value, &o.mu);
    } else if (key == "sample") {
      ok = absl::SimpleAtoi(value, &o.sample) && o.sample >= 1;
    } else {
      Usage(absl::StrCat("unknown flag ", arg));
    }
    if (!ok) Usage(absl::StrCat("bad value in ", arg));
  }
  if (o.out.empty()) Usage("--out is required");
  return o;
}

// bench/model_d_bench.cc's SettledModel: Prepare and two taps at Gamma 5;
// or that model's state, read from state_path if that file exists.
GranularDynamicsModel SettledModel(const std::string& state_path) {
  GranularDynamicsModel m(*Preset("paper-D"), 0);
  if (!state_path.empty()) {
    std::ifstream in(state_path, std::ios::binary);
    if (in) {
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      if (!m.RestoreState(bytes).ok()) Usage(absl::StrCat("bad state in ", state_path));
      return m;
    }
  }
  if (!m.Prepare().ok()) std::abort();
  for (uint32_t tap = 1; tap <= 2; ++tap) {
    if (!m.Tap(5.0, tap).ok()) std::abort();
  }
  if (!state_path.empty()) std::ofstream(state_path, std::ios::binary) << m.SaveState();
  return m;
}

// FNV-1a over the bytes of the final positions, velocities and spins: equal
// checksums mean bit-identical runs (e.g. before and after a kernel change).
uint64_t StateChecksum(const DemEngine& dem) {
  uint64_t h = 1469598103934665603ull;
  for (const std::vector<double>* a : {&dem.x(), &dem.z(), &dem.vx(), &dem.vz(), &dem.omega()}) {
    for (double v : *a) {
      unsigned char bytes[sizeof v];
      std::memcpy(bytes, &v, sizeof v);
      for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    }
  }
  return h;
}

double MeanHeight(const DemEngine& dem) {
  double sum = 0.0;
  for (double z : dem.z()) sum += z;
  return sum / dem.size();
}

void WriteDataFile(const std::string& path, const DemEngine& dem) {
  std::ofstream f(path);
  const double top = *std::max_element(dem.z().begin(), dem.z().end());
  f << std::setprecision(17);
  f << "LAMMPS data file: tapsim paper-D bed, settled (z -> y)\n\n"
    << dem.size() << " atoms\n1 atom types\n\n"
    << "0 " << dem.width() << " xlo xhi\n"
    << "-1 " << top + 2.0 << " ylo yhi\n"
    << "-0.5 0.5 zlo zhi\n\n"
    // atom-ID type diameter density x y z; the input sets each mass to 1.
    << "Atoms # sphere\n\n";
  for (int k = 0; k < dem.size(); ++k) {
    f << k + 1 << " 1 " << 2.0 * dem.radius()[k] << " 1 " << dem.x()[k] << " " << dem.z()[k]
      << " 0\n";
  }
  if (!f) Usage(absl::StrCat("cannot write ", path));
}

void WriteParams(const std::string& path, const Options& o, const DemParams& p, double width,
                 double omega, double z0, int64_t pulse_steps) {
  std::ofstream f(path);
  f << std::setprecision(17);
  f << "# written by tapsim_compare_model_d\n"
    << "variable settle_steps equal " << o.settle << "\n"
    << "variable pulse_steps equal " << pulse_steps << "\n"
    << "variable after_steps equal " << o.tap - pulse_steps << "\n"
    << "variable sample equal " << o.sample << "\n"
    << "variable Gamma equal " << o.gamma << "\n"
    << "variable omega equal " << omega << "\n"
    << "variable z0 equal " << z0 << "\n"
    << "variable width equal " << width << "\n"
    << "variable dt equal " << p.dt << "\n"
    << "variable g equal " << p.g << "\n"
    << "variable k_n equal " << p.k_n << "\n"
    << "variable gamma_n equal " << p.gamma_n << "\n"
    << "variable k_s equal " << p.k_s << "\n"
    << "variable x_gamma_t equal " << p.gamma_s / p.gamma_n << "\n"  // LAMMPS: gamma_t / gamma_n
    << "variable mu equal " << p.mu << "\n"
    << "variable skin equal " << p.skin << "\n";
  if (!f) Usage(absl::StrCat("cannot write ", path));
}

struct Figures {
  double seconds = 0.0, cpu_seconds = 0.0;  // wall clock, process CPU
  int64_t steps = 0;
  double rest_cm = 0.0, max_cm = 0.0, max_cm_time = 0.0, final_cm = 0.0, final_ke = 0.0;
  // Kinetic energy per disk at the first sample after the pulse (lab frame;
  // mostly the bed's flight as a whole).
  double flight_ke = -1.0;
  double flight_ke_time = 0.0;
};

// The protocol (file comment); the container as in GranularDynamicsModel::Run.
Figures RunProtocol(DemEngine& dem, const Options& o, double omega, double z0,
                    int64_t pulse_steps) {
  Figures r;
  const double dt = dem.params().dt;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const std::clock_t cpu_start = std::clock();
  dem.Run(o.settle);
  r.rest_cm = r.max_cm = MeanHeight(dem);
  for (int64_t s = 1; s <= o.tap; ++s) {
    if (s <= pulse_steps) {
      const double t = s * dt;
      dem.Step(z0 * std::sin(omega * t), z0 * omega * std::cos(omega * t));
    } else {
      dem.Step(0.0, 0.0);
    }
    if (s % o.sample == 0) {
      const double cm = MeanHeight(dem);
      if (cm > r.max_cm) {
        r.max_cm = cm;
        r.max_cm_time = s * dt;
      }
      if (s > pulse_steps && r.flight_ke < 0) {
        r.flight_ke = dem.KineticEnergy() / dem.size();
        r.flight_ke_time = s * dt;
      }
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  r.steps = o.settle + o.tap;
  r.final_cm = MeanHeight(dem);
  r.final_ke = dem.KineticEnergy() / dem.size();
  return r;
}

int Main(int argc, char** argv) {
  const Options o = ParseOptions(argc, argv);
  const GranularDynamicsModel settled = SettledModel(o.state);
  const DemEngine& bed = settled.dem();
  const double omega = settled.omega(), dt = bed.params().dt;
  const double z0 = o.gamma * bed.params().g / (omega * omega);
  const int64_t pulse_steps = static_cast<int64_t>(std::floor(kPi / omega / dt * (1.0 + 1e-12)));
  if (pulse_steps > o.tap) Usage("--tap is shorter than the pulse");
  // The lab frame's floor is back at z = 0 after a tap.
  if (bed.container_z() != 0.0) std::abort();
  DemParams params = bed.params();
  if (o.mu >= 0) params.mu = o.mu;
  WriteDataFile(o.out + "/bed.data", bed);
  WriteParams(o.out + "/params.in", o, params, bed.width(), omega, z0, pulse_steps);

  // A fresh engine at the settled positions, at rest, springs unstretched.
  absl::StatusOr<DemEngine> dem =
      DemEngine::Create(params, bed.width(), bed.x(), bed.z(), bed.radius(), 0.0);
  if (!dem.ok()) {
    std::cerr << dem.status() << "\n";
    return 1;
  }
  const Figures r = RunProtocol(*dem, o, omega, z0, pulse_steps);
  const double rate = static_cast<double>(r.steps) * dem->size() / r.seconds;
  std::cout << std::setprecision(8) << "particles: " << dem->size() << "\n"
            << "omega: " << omega << "\nz0: " << z0 << "\npulse_steps: " << pulse_steps << "\n"
            << "mu: " << params.mu << "\n"
            << "settle_steps: " << o.settle << "\ntap_steps: " << o.tap << "\n"
            << "tapsim_steps: " << r.steps << "\ntapsim_seconds: " << r.seconds << "\n"
            << "tapsim_cpu_seconds: " << r.cpu_seconds << "\n"
            << "tapsim_particle_steps_per_s: " << rate << "\n"
            << "tapsim_rebuilds: " << dem->rebuilds() << "\n"
            << "tapsim_rest_cm: " << r.rest_cm << "\ntapsim_max_cm: " << r.max_cm << "\n"
            << "tapsim_max_cm_time: " << r.max_cm_time << "\n"
            << "tapsim_flight_ke: " << r.flight_ke << "\n"
            << "tapsim_flight_ke_time: " << r.flight_ke_time << "\n"
            << "tapsim_state_checksum: " << std::hex << StateChecksum(*dem) << std::dec << "\n"
            << "tapsim_final_cm: " << r.final_cm << "\ntapsim_final_ke: " << r.final_ke << "\n";
  return 0;
}

}  // namespace
}  // namespace tapsim::sim

int main(int argc, char** argv) { return tapsim::sim::Main(argc, argv); }
