// Times Ruckig's C++ `calculate` on the problems of a file written by
// bench/planner_vs_ruckig_cpp.py, one call at a time, for the side-by-side benchmark with armctl.
//
//   ruckig_timing PROBLEMS OUT [WARMUP]
//
// PROBLEMS: the header "ACPB" u32 version=1, u32 dofs, u32 count, u32 order (2 or 3),
// u32 flags (bit 0: per-direction limits), then for each problem 11 arrays of `dofs` f64 (little
// endian): p0 v0 a0 pf vf af vmax vmin amax amin jmax. Second order: a0 = af = 0, jmax = +inf.
// Without bit 0 the minimum limits are left unset (Ruckig then takes -vmax, -amax).
//
// OUT: "ACPR" u32 version=1, u32 count, u64 clock (the median of an empty timed interval, ns),
// then count f64 durations (s; NaN where it failed), count u64 times (ns), count i32 result
// codes (Ruckig's Result), and a u64: the time of `count` calls back to back, cycling through the
// first 4096 problems (their inputs made beforehand, so they stay in cache), with the clock read
// only at its ends (ns).
//
// Every input is set before the clock starts; the clock brackets `calculate` alone. WARMUP
// (default 1000) problems are planned untimed first, then the back-to-back calls, then the
// problems one at a time.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <ruckig/ruckig.hpp>

namespace {

struct Header {
    uint32_t dofs, count, order, flags;
};

[[noreturn]] void die(const char* what) {
    std::fprintf(stderr, "ruckig_timing: %s\n", what);
    std::exit(2);
}

uint64_t clock_overhead() {
    std::vector<uint64_t> t(20001);
    for (auto& x : t) {
        const auto a = std::chrono::steady_clock::now();
        const auto b = std::chrono::steady_clock::now();
        x = std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
    std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
    return t[t.size() / 2];
}

template<size_t DOFs>
void fill(ruckig::InputParameter<DOFs>& inp, const double* row, const Header& h) {
    const size_t n = DOFs;
    const double* a = row;
    for (size_t i = 0; i < n; ++i) {
        inp.current_position[i] = a[0 * n + i];
        inp.current_velocity[i] = a[1 * n + i];
        inp.current_acceleration[i] = a[2 * n + i];
        inp.target_position[i] = a[3 * n + i];
        inp.target_velocity[i] = a[4 * n + i];
        inp.target_acceleration[i] = a[5 * n + i];
        inp.max_velocity[i] = a[6 * n + i];
        inp.max_acceleration[i] = a[8 * n + i];
        inp.max_jerk[i] = a[10 * n + i];
    }
    if (h.flags & 1u) {
        std::array<double, DOFs> vmin, amin;
        for (size_t i = 0; i < n; ++i) {
            vmin[i] = a[7 * n + i];
            amin[i] = a[9 * n + i];
        }
        inp.min_velocity = vmin;
        inp.min_acceleration = amin;
    } else {
        inp.min_velocity.reset();
        inp.min_acceleration.reset();
    }
}

template<size_t DOFs>
uint64_t run(const Header& h, const std::vector<double>& data, size_t warmup, std::vector<double>& dur, std::vector<uint64_t>& ns, std::vector<int32_t>& code) {
    ruckig::Ruckig<DOFs> otg {0.001};
    ruckig::InputParameter<DOFs> inp;
    ruckig::Trajectory<DOFs> traj;
    const size_t stride = 11 * DOFs;
    for (size_t k = 0; k < std::min<size_t>(warmup, h.count); ++k) {
        fill(inp, data.data() + k * stride, h);
        otg.calculate(inp, traj);
    }
    uint64_t batch;
    {
        std::vector<ruckig::InputParameter<DOFs>> all(std::min<size_t>(h.count, 4096));
        for (size_t k = 0; k < all.size(); ++k) {
            fill(all[k], data.data() + k * stride, h);
        }
        int32_t sink = 0;
        const auto t0 = std::chrono::steady_clock::now();
        for (size_t k = 0, j = 0; k < h.count; ++k, j = (j + 1 == all.size()) ? 0 : j + 1) {
            sink += static_cast<int32_t>(otg.calculate(all[j], traj));
        }
        const auto t1 = std::chrono::steady_clock::now();
        batch = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
        volatile int32_t keep = sink;
        (void)keep;
    }
    for (size_t k = 0; k < h.count; ++k) {
        fill(inp, data.data() + k * stride, h);
        const auto t0 = std::chrono::steady_clock::now();
        const ruckig::Result r = otg.calculate(inp, traj);
        const auto t1 = std::chrono::steady_clock::now();
        ns[k] = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
        code[k] = static_cast<int32_t>(r);
        dur[k] = (r == ruckig::Result::Working) ? traj.get_duration() : std::nan("");
    }
    return batch;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        die("usage: ruckig_timing PROBLEMS OUT [WARMUP]");
    }
    const size_t warmup = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 1000;
    FILE* f = std::fopen(argv[1], "rb");
    if (!f) die("cannot open the problems file");
    char magic[4];
    uint32_t version;
    Header h;
    if (std::fread(magic, 1, 4, f) != 4 || std::memcmp(magic, "ACPB", 4) != 0) die("not a problems file");
    if (std::fread(&version, 4, 1, f) != 1 || version != 1) die("unknown problems file version");
    if (std::fread(&h, sizeof h, 1, f) != 1) die("short header");
    std::vector<double> data(size_t(h.count) * 11 * h.dofs);
    if (std::fread(data.data(), sizeof(double), data.size(), f) != data.size()) die("short problems file");
    std::fclose(f);

    std::vector<double> dur(h.count);
    std::vector<uint64_t> ns(h.count);
    std::vector<int32_t> code(h.count);
    const uint64_t overhead = clock_overhead();
    uint64_t batch = 0;
    switch (h.dofs) {
        case 1: batch = run<1>(h, data, warmup, dur, ns, code); break;
        case 2: batch = run<2>(h, data, warmup, dur, ns, code); break;
        case 3: batch = run<3>(h, data, warmup, dur, ns, code); break;
        case 4: batch = run<4>(h, data, warmup, dur, ns, code); break;
        case 5: batch = run<5>(h, data, warmup, dur, ns, code); break;
        case 6: batch = run<6>(h, data, warmup, dur, ns, code); break;
        case 7: batch = run<7>(h, data, warmup, dur, ns, code); break;
        default: die("dofs must be 1 to 7");
    }

    FILE* o = std::fopen(argv[2], "wb");
    if (!o) die("cannot open the output file");
    const uint32_t one = 1, count = h.count;
    std::fwrite("ACPR", 1, 4, o);
    std::fwrite(&one, 4, 1, o);
    std::fwrite(&count, 4, 1, o);
    std::fwrite(&overhead, 8, 1, o);
    std::fwrite(dur.data(), sizeof(double), dur.size(), o);
    std::fwrite(ns.data(), sizeof(uint64_t), ns.size(), o);
    std::fwrite(code.data(), sizeof(int32_t), code.size(), o);
    std::fwrite(&batch, 8, 1, o);
    if (std::fclose(o) != 0) die("cannot write the output file");
    return 0;
}
