/* armctl from C++ (armctl.hpp): a jerk-limited plan, then the PUMA 560 driven in a closed loop by
 * a controller told a torque-rate limit, its plans third order.
 *
 *   cargo build --release -p armctl-capi
 *   c++ -std=c++17 -Wall -Icrates/armctl-capi/include crates/armctl-capi/examples/cpp/closed_loop.cpp \
 *       -Ltarget/release -larmctl_capi -Wl,-rpath,$PWD/target/release -o closed_loop_cpp
 *   ./closed_loop_cpp
 *
 * Exit status 0 when the controller holds with every joint within 1 mrad of its target. */
#include "armctl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  try {
    // A refused call throws, with the library's text.
    try {
      armctl::Arm::from_urdf_string("<robot name='r'><link name='a'>");
    } catch (const armctl::Error& e) {
      std::printf("a URDF that does not parse: status %d: %s\n", static_cast<int>(e.status()), e.what());
    }

    // 1. A third-order plan: one joint, 1 rad from rest to rest, 1 rad/s, 2 rad/s², 10 rad/s³.
    ArmctlPlanProblem problem = armctl::plan_problem(1);
    problem.target_position[0] = 1.0;
    problem.max_velocity[0] = 1.0;
    problem.max_acceleration[0] = 2.0;
    problem.max_jerk[0] = 10.0;
    problem.third_order = true;
    armctl::Trajectory jerk = armctl::plan(problem);
    armctl::JointStates mid = jerk.at(0.5 * jerk.duration());
    std::printf("order %u plan: %.4f s; at half time %.4f rad, %.4f rad/s\n", jerk.order(), jerk.duration(), mid.position[0],
                mid.velocity[0]);

    // 2. The closed loop on the PUMA 560 (full plant: friction, noisy sensors; no backlash).
    armctl::Arm arm = armctl::Arm::builtin("puma560");
    const std::size_t n = arm.dof();
    ArmctlControllerConfig config = armctl::Controller::defaults(ARMCTL_PRESET_MODEL);
    config.has_max_torque_rate = true;
    for (std::size_t j = 0; j < n; j++) config.max_torque_rate[j] = 5000.0;  // N·m/s
    armctl::Controller ctl(arm, config);
    armctl::Plant plant(arm, 11);
    std::vector<double> start(n, 0.0), target(n, 0.0);
    start[1] = -0.5;
    start[2] = 0.2;
    for (std::size_t j = 0; j < n; j++) target[j] = start[j] + (j < 3 ? 0.3 : 0.0);
    plant.reset(start, std::vector<double>(n, 0.0));

    std::vector<double> q(n), qd(n), torque(n), last(n, 0.0);
    double largest_step = 0.0;
    bool moved = false, fault = false;
    ArmctlEvent e;
    for (int tick = 0; tick < 5000; tick++) {
      double t = tick * ctl.dt(), measured_at = 0.0;
      plant.measure(measured_at, q.data(), qd.data());
      fault = !ctl.update(t, measured_at, q.data(), qd.data(), torque.data());
      if (!moved) {
        std::printf("move %u queued\n", ctl.move_to(target));
        moved = true;
      }
      for (std::size_t j = 0; j < n; j++) largest_step = std::max(largest_step, std::fabs(torque[j] - last[j]));
      last = torque;
      plant.step(torque.data());
      while (ctl.poll(e)) {
        if (e.kind == ARMCTL_EVENT_KIND_FAULT || e.kind == ARMCTL_EVENT_KIND_REPLAN || e.kind == ARMCTL_EVENT_KIND_ARRIVAL)
          std::printf("%7.3f s  %-8s %s\n", e.time, e.name, e.message);
      }
      if (fault || (tick > 100 && ctl.state() == ARMCTL_CONTROL_STATE_HOLDING)) break;
    }
    std::vector<double> link(n), speed(n), shaft(n);
    plant.true_state(link.data(), speed.data(), shaft.data());
    double worst = 0.0;
    for (std::size_t j = 0; j < n; j++) worst = std::max(worst, std::fabs(link[j] - target[j]));
    std::printf("state %d; the joints %.3f mrad from the target at worst; the largest torque step %.3f N·m (limit %.3f)\n",
                static_cast<int>(ctl.state()), 1e3 * worst, largest_step, 5000.0 * ctl.dt());
    return (!fault && ctl.state() == ARMCTL_CONTROL_STATE_HOLDING && worst < 1e-3) ? 0 : 1;
  } catch (const armctl::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
