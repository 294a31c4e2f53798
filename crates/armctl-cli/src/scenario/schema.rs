//! The file's shape: every table refuses keys it does not know; everything but the arm and
//! the moves has a default.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    pub(super) name: Option<String>,
    pub(super) description: Option<String>,
    pub(super) arm: ArmSection,
    pub(super) payload: Option<PayloadSpec>,
    pub(super) medium: Option<TankSpec>,
    #[serde(default)]
    pub(super) plant: PlantSection,
    #[serde(default)]
    pub(super) controller: ControllerSection,
    #[serde(default)]
    pub(super) run: RunSection,
    pub(super) moves: Vec<MoveSpec>,
    #[serde(default)]
    pub(super) changes: Vec<ChangeSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ArmSection {
    pub(super) model: Option<String>,
    pub(super) urdf: Option<String>,
    pub(super) tip_link: Option<String>,
    pub(super) start: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PayloadSpec {
    pub(super) mass: f64,
    #[serde(default)]
    pub(super) com: [f64; 3],
    #[serde(default)]
    pub(super) inertia: [f64; 6],
}

impl PayloadSpec {
    pub(super) fn payload(&self) -> Payload {
        Payload::from_components(self.mass, self.com, self.inertia)
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TankSpec {
    pub(super) min: [f64; 3],
    pub(super) max: [f64; 3],
    #[serde(default)]
    pub(super) linear_drag: f64,
    #[serde(default)]
    pub(super) quadratic_drag: f64,
}

impl TankSpec {
    /// Each corner's coordinates finite, at its own key (`medium.min[2]`): the plant's check
    /// names only "the tank corner".
    pub(super) fn check(&self, cx: &Ctx, key: &str) -> Result<(), ScenarioError> {
        for (corner, v) in [("min", &self.min), ("max", &self.max)] {
            if let Some(k) = (0..3).find(|&k| !v[k].is_finite()) {
                return Err(cx.invalid(
                    &format!("{key}.{corner}[{k}]"),
                    format!("{} is not a finite number", v[k]),
                ));
            }
        }
        if let Some(k) = (0..3).find(|&k| self.min[k] > self.max[k]) {
            return Err(cx.invalid(
                &format!("{key}.min[{k}]"),
                format!(
                    "{} is above max[{k}] = {}: the lower corner must not exceed the upper one",
                    self.min[k], self.max[k]
                ),
            ));
        }
        Ok(())
    }

    pub(super) fn tank(&self) -> WaterTank {
        WaterTank {
            min: self.min,
            max: self.max,
            linear_drag: self.linear_drag,
            quadratic_drag: self.quadratic_drag,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlantSection {
    pub(super) dt: Option<f64>,
    pub(super) seed: Option<u64>,
    pub(super) substeps: Option<u32>,
    pub(super) backlash_substeps: Option<u32>,
    pub(super) current_limit: Option<bool>,
    pub(super) back_emf: Option<bool>,
    pub(super) armature: Option<bool>,
    pub(super) viscous: Option<bool>,
    pub(super) coulomb: Option<bool>,
    pub(super) stiction: Option<bool>,
    pub(super) backlash: Option<bool>,
    pub(super) backlash_frequency: Option<f64>,
    pub(super) backlash_damping_ratio: Option<f64>,
    pub(super) end_stops: Option<bool>,
    pub(super) end_stop_frequency: Option<f64>,
    pub(super) end_stop_damping_ratio: Option<f64>,
    #[serde(default)]
    pub(super) sensors: SensorSection,
    #[serde(default)]
    pub(super) brakes: BrakeSection,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Side {
    Motor,
    Link,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SensorSection {
    pub(super) side: Option<Side>,
    pub(super) encoder_counts: Option<u32>,
    pub(super) velocity_noise: Option<f64>,
    pub(super) velocity_noise_floor: Option<f64>,
    pub(super) delay_ticks: Option<usize>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BrakeSection {
    pub(super) enabled: Option<bool>,
    pub(super) engaged_at_start: Option<bool>,
    pub(super) release_on_command: Option<bool>,
    pub(super) release_threshold: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum SchemeChoice {
    Model,
    Paper,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum AccelerationDefaultsChoice {
    StartPose,
    PerMove,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum SupervisorModeChoice {
    Feasibility,
    Paper,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObserverSection {
    pub(super) enabled: Option<bool>,
    pub(super) bandwidth: Option<f64>,
    pub(super) velocity_bandwidth: Option<f64>,
    pub(super) tachometer_gain: Option<f64>,
    pub(super) compensation: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum GainsChoice {
    Tuned,
    Paper,
    TorqueScaled,
    Custom,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ControllerSection {
    pub(super) scheme: Option<SchemeChoice>,
    pub(super) gains: Option<GainsChoice>,
    pub(super) custom_gains: Option<Vec<JointGainsSpec>>,
    pub(super) max_velocity: Option<Vec<f64>>,
    pub(super) max_acceleration: Option<Vec<f64>>,
    pub(super) max_torque: Option<Vec<f64>>,
    pub(super) alarm_error: Option<Vec<f64>>,
    pub(super) acceleration_margin: Option<f64>,
    pub(super) acceleration_defaults: Option<AccelerationDefaultsChoice>,
    pub(super) saturation_ticks: Option<usize>,
    pub(super) stale_after: Option<f64>,
    pub(super) max_torque_rate: Option<Vec<f64>>,
    pub(super) max_jerk: Option<Vec<f64>>,
    pub(super) stall_ticks: Option<usize>,
    pub(super) arrival_position: Option<f64>,
    pub(super) arrival_velocity: Option<f64>,
    #[serde(default)]
    pub(super) servo: ServoSection,
    #[serde(default)]
    pub(super) supervisor: SupervisorSection,
    #[serde(default)]
    pub(super) plan: PlanSection,
    pub(super) observer: Option<ObserverSection>,
    pub(super) identify_payload: Option<bool>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JointGainsSpec {
    pub(super) proportional: f64,
    pub(super) integral: f64,
    pub(super) derivative: f64,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum IntegralChoice {
    Strict,
    Averaged,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum SmoothingChoice {
    Off,
    VelocityInput,
    CommandOutput,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum VelocityChoice {
    Tachometer,
    EncoderDifference,
    Observer,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ServoSection {
    pub(super) integral: Option<IntegralChoice>,
    pub(super) integral_horizon: Option<f64>,
    pub(super) strict_integral_when_holding: Option<bool>,
    pub(super) smoothing: Option<SmoothingChoice>,
    pub(super) smoothing_memory: Option<usize>,
    pub(super) velocity: Option<VelocityChoice>,
    pub(super) feedforward_acceleration: Option<bool>,
    pub(super) feedforward_gravity: Option<bool>,
    pub(super) bumpless_time_constant: Option<f64>,
    pub(super) integral_deadband: Option<f64>,
    pub(super) integral_closing_horizon: Option<f64>,
    pub(super) model_feedforward: Option<bool>,
    pub(super) payload_feedforward: Option<bool>,
    pub(super) gain_schedule: Option<bool>,
    pub(super) coupled_feedback: Option<bool>,
    pub(super) coupled_rate_limit: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum ActionChoice {
    Replan,
    AbortAndHold,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SupervisorSection {
    pub(super) enabled: Option<bool>,
    pub(super) mode: Option<SupervisorModeChoice>,
    pub(super) predict: Option<bool>,
    pub(super) action: Option<ActionChoice>,
    pub(super) ease: Option<f64>,
    pub(super) min_fraction: Option<f64>,
    pub(super) max_replans: Option<u32>,
    pub(super) replan_latency: Option<f64>,
    pub(super) forbid_overspeed: Option<bool>,
    pub(super) min_samples: Option<usize>,
    pub(super) state_samples: Option<usize>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum SyncChoice {
    Paper,
    Exact,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum ShapeChoice {
    Spread,
    Trapezoid,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlanSection {
    pub(super) synchronization: Option<SyncChoice>,
    pub(super) shape: Option<ShapeChoice>,
    pub(super) daring_fraction: Option<f64>,
    pub(super) reject_illogical: Option<bool>,
    pub(super) forbid_overspeed: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RunSection {
    pub(super) max_duration: Option<f64>,
    pub(super) stop_when_settled: Option<bool>,
    pub(super) settle: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MoveSpec {
    pub(super) at: Option<f64>,
    pub(super) target: Option<Vec<f64>>,
    pub(super) pose: Option<PoseSpec>,
    pub(super) velocity: Option<Vec<f64>>,
    pub(super) label: Option<String>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PoseSpec {
    pub(super) position: [f64; 3],
    pub(super) rpy: Option<[f64; 3]>,
    pub(super) quaternion: Option<[f64; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ChangeSpec {
    pub(super) at: f64,
    pub(super) payload: Option<PayloadSpec>,
    pub(super) drop_payload: Option<bool>,
    pub(super) medium: Option<TankSpec>,
    pub(super) leave_medium: Option<bool>,
    pub(super) brakes: Option<bool>,
}
