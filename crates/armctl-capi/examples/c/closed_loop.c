/* armctl from C: plan a move, then drive the simulated VIC-ARM in a closed loop with the
 * controller, as a program on a robot's computer would drive the real one (read, update,
 * command, once a period).
 *
 *   cargo build --release -p armctl-capi
 *   cc -std=c11 -Wall -Icrates/armctl-capi/include crates/armctl-capi/examples/c/closed_loop.c \
 *      -Ltarget/release -larmctl_capi -Wl,-rpath,$PWD/target/release -lm -o closed_loop
 *   ./closed_loop
 *
 * Exit status 0 when the controller holds with every drive shaft within 1 mrad of its target. */
#include "armctl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define DOF 6

/* Stop on a refused call, printing its status and the library's text. */
#define CHECK(call)                                                                             \
    do {                                                                                        \
        ArmctlStatus s_ = (call);                                                               \
        if (s_ != ARMCTL_STATUS_OK) {                                                           \
            fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, armctl_status_name(s_),      \
                    armctl_last_error());                                                       \
            exit(2);                                                                            \
        }                                                                                       \
    } while (0)

int main(void) {
    printf("armctl %s\n", armctl_version());

    /* A refused call: a status, and a text that says why. Nothing is written but the null handle. */
    ArmctlArm *none = NULL;
    ArmctlStatus s = armctl_arm_builtin("vic-arm", &none);
    printf("armctl_arm_builtin(\"vic-arm\"): %s: %s\n", armctl_status_name(s), armctl_last_error());

    ArmctlArm *arm = NULL;
    CHECK(armctl_arm_builtin("vicarm", &arm));
    size_t dof = 0;
    CHECK(armctl_arm_dof(arm, &dof));
    if (dof != DOF) {
        fprintf(stderr, "the VIC-ARM has %zu joints\n", dof);
        return 2;
    }

    /* 1. Plan: three joints 10 degrees each, from rest to rest, at 1 rad/s and 2 rad/s². */
    const double start[DOF] = {0.0, 0.3, -0.4, 0.0, 0.0, 0.0};
    double target[DOF];
    for (int j = 0; j < DOF; j++) target[j] = start[j] + (j < 3 ? 0.17453292519943295 /* 10 degrees, rad */ : 0.0);
    ArmctlPlanProblem problem;
    CHECK(armctl_plan_problem_init(&problem, DOF));
    for (int j = 0; j < DOF; j++) {
        problem.position[j] = start[j];
        problem.target_position[j] = target[j];
        problem.max_velocity[j] = 1.0;
        problem.max_acceleration[j] = 2.0;
    }
    ArmctlTrajectory *plan = NULL;
    CHECK(armctl_plan(&problem, &plan));
    double duration = 0.0;
    CHECK(armctl_trajectory_duration(plan, &duration));
    double q[DOF], qd[DOF], qdd[DOF];
    CHECK(armctl_trajectory_at(plan, 0.5 * duration, q, qd, qdd, DOF));
    printf("plan: %.4f s; at half time joint 0 is at %.4f rad, %.4f rad/s\n", duration, q[0], qd[0]);
    armctl_trajectory_free(plan);

    /* A problem the planner refuses, told apart by its status. */
    problem.max_acceleration[1] = -2.0;
    s = armctl_plan(&problem, &plan);
    printf("a negative acceleration limit: %s: %s\n", armctl_status_name(s), armctl_last_error());

    /* 2. The closed loop: the controller with its defaults, the simulated arm with friction,
     *    backlash, noisy sensors and a 1 kg payload the controller is not told of. */
    ArmctlController *ctl = NULL;
    CHECK(armctl_controller_new(arm, NULL, &ctl));
    double dt = 0.0;
    CHECK(armctl_controller_dt(ctl, &dt));
    ArmctlPlant *plant = NULL;
    CHECK(armctl_plant_new(arm, 7, false, &plant));
    const double zero[DOF] = {0};
    CHECK(armctl_plant_reset(plant, start, zero, DOF));
    const double com[3] = {0.0, 0.0, 0.05};
    CHECK(armctl_plant_set_payload(plant, 1.0, com));

    double torque[DOF];
    uint32_t move = 0;
    int arrived = 0;
    ArmctlControlState state = ARMCTL_CONTROL_STATE_IDLE;
    for (int tick = 0; tick < 4000; tick++) {
        double t = tick * dt, measured_at = 0.0;
        CHECK(armctl_plant_measure(plant, &measured_at, q, qd, DOF));
        CHECK(armctl_controller_update(ctl, t, measured_at, q, qd, DOF, torque, DOF));
        if (tick == 0) {
            CHECK(armctl_controller_move_to(ctl, target, NULL, DOF, &move));
            printf("move %u queued\n", move);
        }
        CHECK(armctl_plant_step(plant, torque, DOF));
        ArmctlEvent e;
        bool got = false;
        for (;;) {
            CHECK(armctl_controller_poll_event(ctl, &e, &got));
            if (!got) break;
            if (e.kind == ARMCTL_EVENT_KIND_ARRIVAL) arrived++;
            if (e.kind != ARMCTL_EVENT_KIND_ACCEPTED) printf("%7.3f s  %-8s %s\n", e.time, e.name, e.message);
        }
        CHECK(armctl_controller_state(ctl, &state));
        if (tick > 100 && state == ARMCTL_CONTROL_STATE_HOLDING && arrived >= 3) break;
    }

    /* Judged by the truth no sensor reads: the drive shafts (the links differ from them by the
     * gears' backlash, up to 0.5 degrees on the wrist). */
    double link[DOF], speed[DOF], shaft[DOF];
    CHECK(armctl_plant_true_state(plant, link, speed, shaft, DOF));
    double worst = 0.0, worst_link = 0.0;
    for (int j = 0; j < DOF; j++) {
        worst = fmax(worst, fabs(shaft[j] - target[j]));
        worst_link = fmax(worst_link, fabs(link[j] - target[j]));
    }
    printf("state %d, %d arrivals; the drive shafts %.3f mrad from the target at worst (the links, "
           "through the backlash, %.3f mrad)\n",
           (int)state, arrived, 1e3 * worst, 1e3 * worst_link);

    armctl_plant_free(plant);
    armctl_controller_free(ctl);
    armctl_arm_free(arm);
    armctl_arm_free(none); /* null: ignored */
    return (state == ARMCTL_CONTROL_STATE_HOLDING && worst < 1e-3) ? 0 : 1;
}
