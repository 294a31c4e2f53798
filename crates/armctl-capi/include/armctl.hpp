// armctl's C++ wrapper over the C ABI (armctl.h): RAII handles, an exception for every refused
// call. Header-only, C++17. SI units throughout (rad, rad/s, rad/s², N·m, kg, s).
//
// Every wrapper owns its handle (movable, not copyable) and frees it when it goes. A refused call
// throws armctl::Error carrying the status and the library's text (which names the argument, the
// joint and the setting). Controller::update is the exception: it is the real-time tick, so it
// throws only for a refused call (a wrong length, a time that does not advance) and reports a
// controller in fault by returning false — its torques are written and must be sent.
#ifndef ARMCTL_HPP
#define ARMCTL_HPP

#include "armctl.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace armctl {

// A refused call: its status and the library's text.
class Error : public std::runtime_error {
 public:
  Error(ArmctlStatus status, const std::string& what) : std::runtime_error(what), status_(status) {}
  ArmctlStatus status() const noexcept { return status_; }

 private:
  ArmctlStatus status_;
};

// Throw armctl::Error unless `status` is ARMCTL_STATUS_OK.
inline void check(ArmctlStatus status) {
  if (status != ARMCTL_STATUS_OK) {
    throw Error(status, std::string(armctl_status_name(static_cast<uint32_t>(status))) + ": " + armctl_last_error());
  }
}

namespace detail {
template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const noexcept { Free(p); }
};
template <class T, void (*Free)(T*)>
using Handle = std::unique_ptr<T, Deleter<T, Free>>;
}  // namespace detail

// One state per joint: positions (rad), velocities (rad/s), accelerations (rad/s²).
struct JointStates {
  std::vector<double> position, velocity, acceleration;
};

// An arm model: built in, or from a URDF.
class Arm {
 public:
  // "vicarm", "puma560", "puma560_modified" or "stanford".
  static Arm builtin(const std::string& name) {
    ArmctlArm* p = nullptr;
    check(armctl_arm_builtin(name.c_str(), &p));
    return Arm(p);
  }
  // The chain from the root to `tip_link` (empty: the tree's single leaf).
  static Arm from_urdf_file(const std::string& path, const std::string& tip_link = "") {
    ArmctlArm* p = nullptr;
    check(armctl_arm_from_urdf_file(path.c_str(), tip_link.empty() ? nullptr : tip_link.c_str(), &p));
    return Arm(p);
  }
  static Arm from_urdf_string(const std::string& xml, const std::string& tip_link = "") {
    ArmctlArm* p = nullptr;
    check(armctl_arm_from_urdf_string(xml.c_str(), tip_link.empty() ? nullptr : tip_link.c_str(), &p));
    return Arm(p);
  }
  std::size_t dof() const {
    std::size_t n = 0;
    check(armctl_arm_dof(p_.get(), &n));
    return n;
  }
  // The flange's pose at `position` (rad): a row-major homogeneous 4×4 matrix, translation in m.
  std::array<double, 16> flange_pose(const std::vector<double>& position) const {
    std::array<double, 16> pose{};
    check(armctl_arm_flange_pose(p_.get(), position.data(), position.size(), pose.data()));
    return pose;
  }
  const ArmctlArm* get() const noexcept { return p_.get(); }

 private:
  explicit Arm(ArmctlArm* p) : p_(p) {}
  detail::Handle<ArmctlArm, armctl_arm_free> p_;
};

// A planned trajectory.
class Trajectory {
 public:
  std::size_t dof() const {
    std::size_t n = 0;
    check(armctl_trajectory_dof(p_.get(), &n));
    return n;
  }
  // s.
  double duration() const {
    double d = 0.0;
    check(armctl_trajectory_duration(p_.get(), &d));
    return d;
  }
  // 2 or 3.
  unsigned order() const {
    uint32_t o = 0;
    check(armctl_trajectory_order(p_.get(), &o));
    return o;
  }
  // Every joint's state at `t` (s).
  JointStates at(double t) const {
    std::size_t n = dof();
    JointStates s{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    check(armctl_trajectory_at(p_.get(), t, s.position.data(), s.velocity.data(), s.acceleration.data(), n));
    return s;
  }
  const ArmctlTrajectory* get() const noexcept { return p_.get(); }
  explicit Trajectory(ArmctlTrajectory* p) : p_(p) {}

 private:
  detail::Handle<ArmctlTrajectory, armctl_trajectory_free> p_;
};

// A problem for `dof` joints, rest to rest at 0, limits to be set (armctl_plan_problem_init).
inline ArmctlPlanProblem plan_problem(std::size_t dof) {
  ArmctlPlanProblem p;
  check(armctl_plan_problem_init(&p, dof));
  return p;
}

inline Trajectory plan(const ArmctlPlanProblem& problem) {
  ArmctlTrajectory* p = nullptr;
  check(armctl_plan(&problem, &p));
  return Trajectory(p);
}

// The controller.
class Controller {
 public:
  // The preset's defaults, every limit from the model.
  static ArmctlControllerConfig defaults(ArmctlPreset preset = ARMCTL_PRESET_MODEL) {
    ArmctlControllerConfig c;
    check(armctl_controller_config_default(static_cast<uint32_t>(preset), &c));
    return c;
  }
  explicit Controller(const Arm& arm) : Controller(arm, defaults()) {}
  Controller(const Arm& arm, const ArmctlControllerConfig& config) {
    ArmctlController* p = nullptr;
    check(armctl_controller_new(arm.get(), &config, &p));
    p_.reset(p);
  }
  std::size_t dof() const {
    std::size_t n = 0;
    check(armctl_controller_dof(p_.get(), &n));
    return n;
  }
  // s.
  double dt() const {
    double d = 0.0;
    check(armctl_controller_dt(p_.get(), &d));
    return d;
  }
  // Queue a move to `position` (rad), at rest or with `velocity` (rad/s); its id.
  uint32_t move_to(const std::vector<double>& position, const std::vector<double>* velocity = nullptr) {
    if (velocity != nullptr && velocity->size() != position.size()) {
      throw Error(ARMCTL_STATUS_BAD_LENGTH, "velocity has " + std::to_string(velocity->size()) + " entries, position " +
                                                std::to_string(position.size()));
    }
    uint32_t id = 0;
    check(armctl_controller_move_to(p_.get(), position.data(), velocity ? velocity->data() : nullptr, position.size(), &id));
    return id;
  }
  // Queue a move of the flange, or of the named frame (empty: the flange), to `pose`, a row-major
  // homogeneous 4x4 matrix in the base frame (translation in m), arriving at rest; its id.
  uint32_t move_to_pose(const std::array<double, 16>& pose, const std::string& frame = std::string()) {
    uint32_t id = 0;
    check(armctl_controller_move_to_pose(p_.get(), pose.data(), frame.empty() ? nullptr : frame.c_str(), &id));
    return id;
  }
  // The tick: `dof()` entries at each pointer. Allocation-free. Returns false when the controller
  // is in fault (the torques are written and must be sent); throws for a refused call.
  bool update(double t, double measured_at, const double* position, const double* velocity, double* torque) {
    std::size_t n = n_ ? n_ : (n_ = dof());
    ArmctlStatus s = armctl_controller_update(p_.get(), t, measured_at, position, velocity, n, torque, n);
    if (s == ARMCTL_STATUS_FAULT) return false;
    check(s);
    return true;
  }
  ArmctlControlState state() const {
    ArmctlControlState s = ARMCTL_CONTROL_STATE_IDLE;
    check(armctl_controller_state(p_.get(), &s));
    return s;
  }
  // The oldest event not yet read into `event`; false when there is none.
  bool poll(ArmctlEvent& event) {
    bool got = false;
    check(armctl_controller_poll_event(p_.get(), &event, &got));
    return got;
  }
  void clear_fault() { check(armctl_controller_clear_fault(p_.get())); }
  bool wants_brakes() const {
    bool b = false;
    check(armctl_controller_wants_brakes(p_.get(), &b));
    return b;
  }
  // A copy of the plan followed now.
  Trajectory trajectory() const {
    ArmctlTrajectory* p = nullptr;
    check(armctl_controller_trajectory(p_.get(), &p));
    return Trajectory(p);
  }

 private:
  detail::Handle<ArmctlController, armctl_controller_free> p_;
  std::size_t n_ = 0;
};

// The simulated arm.
class Plant {
 public:
  Plant(const Arm& arm, uint64_t seed, bool rigid_body = false) {
    ArmctlPlant* p = nullptr;
    check(armctl_plant_new(arm.get(), seed, rigid_body, &p));
    p_.reset(p);
    n_ = arm.dof();
  }
  void reset(const std::vector<double>& position, const std::vector<double>& velocity) {
    if (velocity.size() != position.size()) {
      throw Error(ARMCTL_STATUS_BAD_LENGTH, "velocity has " + std::to_string(velocity.size()) + " entries, position " +
                                                std::to_string(position.size()));
    }
    check(armctl_plant_reset(p_.get(), position.data(), velocity.data(), position.size()));
  }
  // The sensors' reading: its time (s), positions (rad), velocities (rad/s); dof entries each.
  void measure(double& time, double* position, double* velocity) const {
    check(armctl_plant_measure(p_.get(), &time, position, velocity, n_));
  }
  void step(const double* torque) { check(armctl_plant_step(p_.get(), torque, n_)); }
  // The true link positions (rad) and velocities (rad/s), and the drive shafts' positions (rad).
  void true_state(double* position, double* velocity, double* drive_position) const {
    check(armctl_plant_true_state(p_.get(), position, velocity, drive_position, n_));
  }
  // kg, its centre of mass in the flange frame (m).
  void set_payload(double mass, const std::array<double, 3>& com) { check(armctl_plant_set_payload(p_.get(), mass, com.data())); }
  void set_brakes(bool engaged) { check(armctl_plant_set_brakes(p_.get(), engaged)); }
  std::size_t dof() const noexcept { return n_; }

 private:
  detail::Handle<ArmctlPlant, armctl_plant_free> p_;
  std::size_t n_ = 0;
};

}  // namespace armctl

#endif  // ARMCTL_HPP
