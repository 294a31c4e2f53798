//! From the file's tables to a checked [`Scenario`]: the arm, payload, medium, plant and
//! controller built by the core's own constructors, every move queued on a copy of the controller.

use super::*;

pub(super) fn builtin(name: &str) -> Option<ArmModel> {
    match name {
        "vicarm" => Some(ArmModel::vicarm()),
        "puma560" => Some(ArmModel::puma560()),
        "stanford" => Some(ArmModel::stanford()),
        _ => None,
    }
}

pub(super) fn check_len(
    cx: &Ctx,
    key: &str,
    v: &[f64],
    n: usize,
    what: &str,
) -> Result<(), ScenarioError> {
    if v.len() != n {
        return Err(cx.at(
            ErrorKind::WrongType,
            key,
            format!("{what} has {} entries; the arm has {n} joints", v.len()),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(cx.invalid(
                &format!("{key}[{i}]"),
                format!("{x} is not a finite number"),
            ));
        }
    }
    Ok(())
}

pub(super) fn pose_of(cx: &Ctx, key: &str, p: &PoseSpec) -> Result<Isometry3<f64>, ScenarioError> {
    for (i, x) in p.position.iter().enumerate() {
        if !x.is_finite() {
            return Err(cx.invalid(
                &format!("{key}.position[{i}]"),
                format!("{x} is not a finite number"),
            ));
        }
    }
    let rotation = match (p.rpy, p.quaternion) {
        (Some(_), Some(_)) => return Err(cx.invalid(key, "give rpy or quaternion, not both")),
        (None, None) => return Err(cx.at(ErrorKind::MissingKey, &format!("{key}.rpy"), "a pose needs its orientation: rpy = [roll, pitch, yaw] (rad) or quaternion = [w, x, y, z]")),
        (Some([r, pi, y]), None) => {
            if ![r, pi, y].iter().all(|v| v.is_finite()) {
                return Err(cx.invalid(&format!("{key}.rpy"), "must be finite"));
            }
            UnitQuaternion::from_euler_angles(r, pi, y)
        }
        (None, Some([w, x, y, z])) => {
            let q = Quaternion::new(w, x, y, z);
            let norm = q.norm();
            if !(norm.is_finite() && (norm - 1.0).abs() < 1e-6) {
                return Err(cx.invalid(&format!("{key}.quaternion"), format!("norm {norm}: a rotation's quaternion has norm 1")));
            }
            UnitQuaternion::from_quaternion(q)
        }
    };
    Ok(Isometry3::from_parts(
        Translation3::new(p.position[0], p.position[1], p.position[2]),
        rotation,
    ))
}

pub(super) fn build(cx: &Ctx, f: File) -> Result<Scenario, ScenarioError> {
    // the arm
    let arm = match (&f.arm.model, &f.arm.urdf) {
        (Some(_), Some(_)) => return Err(cx.invalid("arm.urdf", "give model or urdf, not both")),
        (None, None) => return Err(cx.at(ErrorKind::MissingKey, "arm.model", "the arm: model = \"vicarm\", \"puma560\" or \"stanford\", or urdf = \"path/to/arm.urdf\"")),
        (Some(name), None) => {
            if f.arm.tip_link.is_some() {
                return Err(cx.invalid("arm.tip_link", "tip_link goes with urdf"));
            }
            builtin(name).ok_or_else(|| cx.invalid("arm.model", format!("unknown arm `{name}`: the built-in arms are vicarm, puma560, stanford")))?
        }
        (None, Some(rel)) => {
            let p = cx.file.parent().unwrap_or(Path::new(".")).join(rel);
            if !p.is_file() {
                return Err(cx.at(ErrorKind::Io, "arm.urdf", format!("{}: no such file", p.display())));
            }
            ArmModel::from_urdf_file_with_tip(&p, f.arm.tip_link.as_deref()).map_err(|e| cx.invalid("arm.urdf", format!("{}: {e}", p.display())))?
        }
    };
    let n = arm.dof();
    let start = match &f.arm.start {
        Some(s) => {
            check_len(cx, "arm.start", s, n, "the start")?;
            s.clone()
        }
        None => arm
            .joints()
            .iter()
            .map(|j| 0.0f64.clamp(j.min_position, j.max_position))
            .collect(),
    };
    for (i, (q, j)) in start.iter().zip(arm.joints()).enumerate() {
        if *q < j.min_position || *q > j.max_position {
            return Err(cx.invalid(
                &format!("arm.start[{i}]"),
                format!(
                    "joint {i} ({}): {q} is outside its range [{}, {}]",
                    j.name, j.min_position, j.max_position
                ),
            ));
        }
    }

    // the plant
    let p = &f.plant;
    let d = PlantConfig::default();
    let s = &p.sensors;
    let b = &p.brakes;
    let encoder_counts = match s.encoder_counts {
        None => d.sensors.encoder_counts,
        Some(0) => None,
        Some(c) => Some(c),
    };
    let plant_config = PlantConfig {
        dt: p.dt.unwrap_or(d.dt),
        substeps: p.substeps.unwrap_or(d.substeps),
        backlash_substeps: p.backlash_substeps.unwrap_or(d.backlash_substeps),
        current_limit: p.current_limit.unwrap_or(d.current_limit),
        back_emf: p.back_emf.unwrap_or(d.back_emf),
        armature: p.armature.unwrap_or(d.armature),
        viscous: p.viscous.unwrap_or(d.viscous),
        coulomb: p.coulomb.unwrap_or(d.coulomb),
        stiction: p.stiction.unwrap_or(d.stiction),
        backlash: p.backlash.unwrap_or(d.backlash),
        backlash_frequency: p.backlash_frequency.unwrap_or(d.backlash_frequency),
        backlash_damping_ratio: p.backlash_damping_ratio.unwrap_or(d.backlash_damping_ratio),
        end_stops: p.end_stops.unwrap_or(d.end_stops),
        end_stop_frequency: p.end_stop_frequency.unwrap_or(d.end_stop_frequency),
        end_stop_damping_ratio: p.end_stop_damping_ratio.unwrap_or(d.end_stop_damping_ratio),
        brakes: b.enabled.unwrap_or(d.brakes),
        brakes_engaged_at_start: b.engaged_at_start.unwrap_or(d.brakes_engaged_at_start),
        brake_release_threshold: if b.release_on_command.unwrap_or(true) {
            b.release_threshold.or(d.brake_release_threshold)
        } else {
            None
        },
        medium: f.medium.map(|m| m.tank()),
        sensors: armctl::sim::SensorConfig {
            side: match s.side {
                None => d.sensors.side,
                Some(Side::Motor) => SensorSide::Motor,
                Some(Side::Link) => SensorSide::Link,
            },
            encoder_counts,
            velocity_noise: s.velocity_noise.unwrap_or(d.sensors.velocity_noise),
            velocity_noise_floor: s
                .velocity_noise_floor
                .unwrap_or(d.sensors.velocity_noise_floor),
            delay_ticks: s.delay_ticks.unwrap_or(d.sensors.delay_ticks),
        },
    };
    if b.release_on_command == Some(false) && b.release_threshold.is_some() {
        return Err(cx.invalid(
            "plant.brakes.release_threshold",
            "a threshold with release_on_command = false is never used: drop one",
        ));
    }
    if let Some(m) = &f.medium {
        m.check(cx, "medium")?;
    }
    let seed = p.seed.unwrap_or(1);
    let payload = f.payload.map(|p| p.payload());
    let mut plant =
        Plant::new(arm.clone(), plant_config, seed).map_err(|e| plant_error(cx, &e, "medium"))?;
    plant
        .reset(&start, &vec![0.0; n])
        .map_err(|e| cx.invalid("arm.start", e.to_string()))?;
    if let Some(pl) = payload {
        plant
            .set_payload(pl)
            .map_err(|e| payload_error(cx, "payload", &e))?;
    }

    // the controller
    let c = &f.controller;
    let dc = match c.scheme {
        None | Some(SchemeChoice::Model) => ControllerConfig::model_at(plant_config.dt),
        Some(SchemeChoice::Paper) => ControllerConfig::paper(),
    };
    let gains = match (c.gains, &c.custom_gains) {
        (None | Some(GainsChoice::Custom), Some(g)) => {
            if g.len() != n {
                return Err(cx.at(
                    ErrorKind::WrongType,
                    "controller.custom_gains",
                    format!("{} entries; the arm has {n} joints", g.len()),
                ));
            }
            Gains::Custom(
                g.iter()
                    .map(|g| JointGains {
                        proportional: g.proportional,
                        integral: g.integral,
                        derivative: g.derivative,
                    })
                    .collect(),
            )
        }
        (Some(GainsChoice::Custom), None) => {
            return Err(cx.at(
                ErrorKind::MissingKey,
                "controller.custom_gains",
                "gains = \"custom\" needs custom_gains, one table per joint",
            ))
        }
        (Some(_), Some(_)) => {
            return Err(cx.invalid(
                "controller.custom_gains",
                "custom_gains go with gains = \"custom\" (or no gains key)",
            ))
        }
        (None, None) => dc.gains.clone(),
        (Some(GainsChoice::Tuned), None) => Gains::Tuned,
        (Some(GainsChoice::Paper), None) => Gains::Paper,
        (Some(GainsChoice::TorqueScaled), None) => Gains::TorqueScaled,
    };
    let sv = &c.servo;
    let ds = dc.servo;
    let integral = match sv.integral {
        None | Some(IntegralChoice::Strict) => {
            if sv.integral_horizon.is_some() {
                return Err(cx.invalid(
                    "controller.servo.integral_horizon",
                    "a horizon goes with integral = \"averaged\"",
                ));
            }
            if sv.integral.is_none() {
                ds.integral
            } else {
                IntegralMode::Strict
            }
        }
        Some(IntegralChoice::Averaged) => IntegralMode::Averaged {
            horizon: sv.integral_horizon.ok_or_else(|| {
                cx.at(
                    ErrorKind::MissingKey,
                    "controller.servo.integral_horizon",
                    "integral = \"averaged\" needs its horizon, s",
                )
            })?,
        },
    };
    let memory = sv.smoothing_memory;
    let smoothing = match sv.smoothing {
        None => {
            if memory.is_some() {
                return Err(cx.invalid(
                    "controller.servo.smoothing_memory",
                    "a memory goes with smoothing = \"velocity_input\" or \"command_output\"",
                ));
            }
            ds.smoothing
        }
        Some(SmoothingChoice::Off) => Smoothing::Off,
        Some(SmoothingChoice::VelocityInput) => Smoothing::VelocityInput(memory.unwrap_or(2)),
        Some(SmoothingChoice::CommandOutput) => Smoothing::CommandOutput(memory.unwrap_or(2)),
    };
    let servo = armctl::control::ServoOptions {
        integral,
        strict_integral_when_holding: sv
            .strict_integral_when_holding
            .unwrap_or(ds.strict_integral_when_holding),
        smoothing,
        velocity: match sv.velocity {
            None => ds.velocity,
            Some(VelocityChoice::Tachometer) => VelocitySource::Tachometer,
            Some(VelocityChoice::EncoderDifference) => VelocitySource::EncoderDifference,
            Some(VelocityChoice::Observer) => VelocitySource::Observer,
        },
        feedforward: FeedForward {
            acceleration: sv
                .feedforward_acceleration
                .unwrap_or(ds.feedforward.acceleration),
            gravity: sv.feedforward_gravity.unwrap_or(ds.feedforward.gravity),
            model: sv.model_feedforward.unwrap_or(ds.feedforward.model),
            payload: sv.payload_feedforward.unwrap_or(ds.feedforward.payload),
        },
        gain_schedule: sv.gain_schedule.unwrap_or(ds.gain_schedule),
        coupled_feedback: sv.coupled_feedback.unwrap_or(ds.coupled_feedback),
        coupled_rate_limit: sv.coupled_rate_limit.unwrap_or(ds.coupled_rate_limit),
        bumpless_time_constant: sv
            .bumpless_time_constant
            .unwrap_or(ds.bumpless_time_constant),
        integral_deadband: sv.integral_deadband.unwrap_or(ds.integral_deadband),
        integral_closing_horizon: sv
            .integral_closing_horizon
            .unwrap_or(ds.integral_closing_horizon),
    };
    if !(servo.integral_deadband.is_finite() && servo.integral_deadband >= 0.0) {
        return Err(cx.invalid(
            "controller.servo.integral_deadband",
            format!(
                "{} must be finite and non-negative",
                servo.integral_deadband
            ),
        ));
    }
    let su = &c.supervisor;
    let dsu = dc.supervisor;
    let supervisor = armctl::control::SupervisorOptions {
        enabled: su.enabled.unwrap_or(dsu.enabled),
        mode: match su.mode {
            None => dsu.mode,
            Some(SupervisorModeChoice::Feasibility) => armctl::control::SupervisorMode::Feasibility,
            Some(SupervisorModeChoice::Paper) => armctl::control::SupervisorMode::Paper,
        },
        predict: su.predict.unwrap_or(dsu.predict),
        action: match su.action {
            None => dsu.action,
            Some(ActionChoice::Replan) => AlarmAction::Replan,
            Some(ActionChoice::AbortAndHold) => AlarmAction::AbortAndHold,
        },
        ease: su.ease.unwrap_or(dsu.ease),
        min_fraction: su.min_fraction.unwrap_or(dsu.min_fraction),
        max_replans: su.max_replans.unwrap_or(dsu.max_replans),
        replan_latency: su.replan_latency.unwrap_or(dsu.replan_latency),
        forbid_overspeed: su.forbid_overspeed.unwrap_or(dsu.forbid_overspeed),
        min_samples: su.min_samples.unwrap_or(dsu.min_samples),
        state_samples: su.state_samples.unwrap_or(dsu.state_samples),
    };
    let pl = &c.plan;
    let dp = dc.plan;
    let plan = armctl::plan::PlanOptions {
        synchronization: match pl.synchronization {
            None => dp.synchronization,
            Some(SyncChoice::Paper) => Synchronization::Paper,
            Some(SyncChoice::Exact) => Synchronization::Exact,
        },
        shape: match pl.shape {
            None => dp.shape,
            Some(ShapeChoice::Spread) => Shape::Spread,
            Some(ShapeChoice::Trapezoid) => Shape::Trapezoid,
        },
        daring_fraction: pl.daring_fraction.unwrap_or(dp.daring_fraction),
        reject_illogical: pl.reject_illogical.unwrap_or(dp.reject_illogical),
        forbid_overspeed: pl.forbid_overspeed.unwrap_or(dp.forbid_overspeed),
    };
    for (key, v) in [
        ("controller.max_velocity", &c.max_velocity),
        ("controller.max_acceleration", &c.max_acceleration),
        ("controller.max_torque", &c.max_torque),
        ("controller.alarm_error", &c.alarm_error),
        ("controller.max_torque_rate", &c.max_torque_rate),
        ("controller.max_jerk", &c.max_jerk),
    ] {
        if let Some(v) = v {
            check_len(cx, key, v, n, key.trim_start_matches("controller."))?;
        }
    }
    let observer_off = matches!(&c.observer, Some(o) if o.enabled == Some(false));
    let mut servo = servo;
    if observer_off && sv.velocity.is_none() && servo.velocity == VelocitySource::Observer {
        // the scheme's velocity source is the observer's: without it, the tachometer
        servo.velocity = VelocitySource::Tachometer;
    }
    let controller = ControllerConfig {
        dt: plant_config.dt,
        gains,
        servo,
        supervisor,
        plan,
        max_velocity: c.max_velocity.clone(),
        max_acceleration: c.max_acceleration.clone(),
        max_torque: c.max_torque.clone(),
        alarm_error: c.alarm_error.clone(),
        acceleration_margin: c.acceleration_margin.unwrap_or(dc.acceleration_margin),
        acceleration_defaults: match c.acceleration_defaults {
            None => dc.acceleration_defaults,
            Some(AccelerationDefaultsChoice::StartPose) => {
                armctl::control::AccelerationDefaults::StartPose
            }
            Some(AccelerationDefaultsChoice::PerMove) => {
                armctl::control::AccelerationDefaults::PerMove
            }
        },
        saturation_ticks: c.saturation_ticks.unwrap_or(dc.saturation_ticks),
        stale_after: c.stale_after.unwrap_or(dc.stale_after),
        max_torque_rate: c.max_torque_rate.clone(),
        jerk: match &c.max_jerk {
            None => dc.jerk.clone(),
            Some(v) => armctl::control::JerkLimits::Given(v.clone()),
        },
        stall_ticks: c.stall_ticks.unwrap_or(dc.stall_ticks),
        arrival_position: c.arrival_position.unwrap_or(dc.arrival_position),
        arrival_velocity: c.arrival_velocity.unwrap_or(dc.arrival_velocity),
        observer: match &c.observer {
            None => dc.observer,
            Some(o) if o.enabled == Some(false) => {
                if o.bandwidth.is_some()
                    || o.velocity_bandwidth.is_some()
                    || o.tachometer_gain.is_some()
                    || o.compensation.is_some()
                {
                    return Err(cx.invalid(
                        "controller.observer.enabled",
                        "settings of an observer that is off are never used: drop one",
                    ));
                }
                None
            }
            Some(o) => {
                let d = dc.observer.unwrap_or_default();
                Some(armctl::control::ObserverOptions {
                    bandwidth: o.bandwidth.unwrap_or(d.bandwidth),
                    velocity_bandwidth: o.velocity_bandwidth.unwrap_or(d.velocity_bandwidth),
                    tachometer_gain: o.tachometer_gain.unwrap_or(d.tachometer_gain),
                    compensation: o.compensation.unwrap_or(d.compensation),
                })
            }
        },
        payload: match c.identify_payload {
            Some(false) => None,
            // identification reads the observer's load estimate: none without it
            None if observer_off => None,
            None => dc.payload,
            Some(true) => Some(
                dc.payload
                    .unwrap_or_else(|| ControllerConfig::model().payload.unwrap_or_default()),
            ),
        },
    };
    let mut checker =
        Controller::new(arm.clone(), controller.clone()).map_err(|e| controller_error(cx, &e))?;

    // when the run stops
    let r = &f.run;
    let max_duration = r.max_duration.unwrap_or(30.0);
    if !(max_duration.is_finite() && max_duration > 0.0 && max_duration <= 3600.0) {
        return Err(cx.invalid(
            "run.max_duration",
            format!("{max_duration} s must lie in (0, 3600] s"),
        ));
    }
    let settle = r.settle.unwrap_or(0.3);
    if !(settle.is_finite() && settle >= 0.0) {
        return Err(cx.invalid(
            "run.settle",
            format!("{settle} s must be finite and non-negative"),
        ));
    }
    if r.stop_when_settled == Some(false) && r.settle.is_some() {
        return Err(cx.invalid(
            "run.settle",
            "a settle time with stop_when_settled = false is never used: drop one",
        ));
    }
    let options = RunOptions {
        max_duration,
        settle: if r.stop_when_settled.unwrap_or(true) {
            Some(settle)
        } else {
            None
        },
    };

    // plant changes
    let mut changes = Vec::new();
    for (i, ch) in f.changes.iter().enumerate() {
        let key = format!("changes[{i}]");
        if !(ch.at.is_finite() && ch.at >= 0.0) {
            return Err(cx.invalid(
                &format!("{key}.at"),
                format!("{} s must be finite and non-negative", ch.at),
            ));
        }
        if ch.at > max_duration {
            return Err(cx.invalid(
                &format!("{key}.at"),
                format!(
                    "{} s is after the run's end, run.max_duration = {max_duration} s",
                    ch.at
                ),
            ));
        }
        let mut kinds = Vec::new();
        if let Some(p) = ch.payload {
            let mut probe = plant.clone();
            probe
                .set_payload(p.payload())
                .map_err(|e| payload_error(cx, &format!("{key}.payload"), &e))?;
            kinds.push(PlantChangeKind::SetPayload(p.payload()));
        }
        match ch.drop_payload {
            Some(true) => kinds.push(PlantChangeKind::DropPayload),
            Some(false) => {
                return Err(cx.invalid(
                    &format!("{key}.drop_payload"),
                    "only drop_payload = true means something",
                ))
            }
            None => {}
        }
        if let Some(m) = ch.medium {
            m.check(cx, &format!("{key}.medium"))?;
            let mut probe = plant.clone();
            probe
                .set_medium(Some(m.tank()))
                .map_err(|e| plant_error(cx, &e, &format!("{key}.medium")))?;
            kinds.push(PlantChangeKind::SetMedium(Some(m.tank())));
        }
        match ch.leave_medium {
            Some(true) => kinds.push(PlantChangeKind::SetMedium(None)),
            Some(false) => {
                return Err(cx.invalid(
                    &format!("{key}.leave_medium"),
                    "only leave_medium = true means something",
                ))
            }
            None => {}
        }
        if let Some(on) = ch.brakes {
            kinds.push(PlantChangeKind::SetBrakes(on));
        }
        match kinds.as_slice() {
            [k] => changes.push(PlantChange { at: ch.at, kind: *k }),
            [] => return Err(cx.at(ErrorKind::MissingKey, &key, "a change needs one of payload, drop_payload, medium, leave_medium, brakes")),
            _ => return Err(cx.invalid(&key, "one change per [[changes]] entry: give one of payload, drop_payload, medium, leave_medium, brakes")),
        }
    }
    changes.sort_by(|a, b| a.at.total_cmp(&b.at));

    // the moves, checked in the order the run asks them, from the state the queue will end in
    if f.moves.is_empty() {
        return Err(cx.at(
            ErrorKind::MissingKey,
            "moves",
            "a scenario needs at least one [[moves]] entry",
        ));
    }
    let m0 = plant.measure();
    checker
        .update(0.0, &m0)
        .map_err(|e| controller_error(cx, &e))?;
    let mut sink = Vec::new();
    checker.take_events(&mut sink);
    if let Some(armctl::control::Event {
        kind: armctl::control::EventKind::Fault { reason },
        ..
    }) = sink
        .iter()
        .find(|e| matches!(e.kind, armctl::control::EventKind::Fault { .. }))
    {
        return Err(cx.invalid(
            "controller",
            format!("the controller faults at the start pose: {reason}"),
        ));
    }
    let mut order: Vec<usize> = (0..f.moves.len()).collect();
    let at = |m: &MoveSpec| m.at.unwrap_or(0.0);
    for (i, m) in f.moves.iter().enumerate() {
        if !(at(m).is_finite() && at(m) >= 0.0) {
            return Err(cx.invalid(
                &format!("moves[{i}].at"),
                format!("{} s must be finite and non-negative", at(m)),
            ));
        }
        if at(m) >= max_duration {
            return Err(cx.invalid(
                &format!("moves[{i}].at"),
                format!(
                    "{} s is not before the run's end, run.max_duration = {max_duration} s",
                    at(m)
                ),
            ));
        }
    }
    order.sort_by(|&a, &b| at(&f.moves[a]).total_cmp(&at(&f.moves[b])));
    let mut moves = Vec::new();
    for i in order {
        let m = &f.moves[i];
        let key = format!("moves[{i}]");
        let line = cx
            .spans
            .locate(&key)
            .map_or(0, |s| cx.spans.line_col(s.start).0);
        if let Some(v) = &m.velocity {
            check_len(cx, &format!("{key}.velocity"), v, n, "velocity")?;
        }
        let (target, from_pose, ttg) = match (&m.target, &m.pose) {
            (Some(_), Some(_)) => {
                return Err(cx.invalid(&key, "give target (joints) or pose (Cartesian), not both"))
            }
            (None, None) => {
                return Err(cx.at(
                    ErrorKind::MissingKey,
                    &format!("{key}.target"),
                    "a move needs target = [joint positions] (rad) or a pose",
                ))
            }
            (Some(t), None) => {
                check_len(cx, &format!("{key}.target"), t, n, "target")?;
                let acc = checker
                    .move_to(t, m.velocity.as_deref())
                    .map_err(|e| move_error(cx, &key, "target", &e))?;
                (t.clone(), false, acc.trajectory.duration())
            }
            (None, Some(p)) => {
                let pose = pose_of(cx, &format!("{key}.pose"), p)?;
                // the joint solution the controller would choose (nearest the queue's end)
                let mut probe = checker.clone();
                let acc = probe
                    .move_to_pose(&pose)
                    .map_err(|e| move_error(cx, &key, "pose", &e))?;
                let q: Vec<f64> = (0..n).map(|j| acc.trajectory.final_position(j)).collect();
                let acc = checker
                    .move_to(&q, m.velocity.as_deref())
                    .map_err(|e| move_error(cx, &key, "pose", &e))?;
                (q, true, acc.trajectory.duration())
            }
        };
        let motion = Move {
            at: at(m),
            position: target,
            velocity: m.velocity.clone(),
        };
        moves.push(ScenarioMove {
            motion,
            label: m.label.clone().unwrap_or_else(|| format!("move {i}")),
            line,
            from_pose,
            planned_time_to_go: ttg,
        });
    }
    let name = f.name.clone().unwrap_or_else(|| {
        cx.file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    Ok(Scenario {
        file: cx.file.to_path_buf(),
        name,
        description: f.description,
        arm,
        plant_config,
        seed,
        start,
        payload,
        controller,
        options,
        moves,
        changes,
    })
}
