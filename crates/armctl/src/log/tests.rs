//! The sinks against the run they logged: every value read back equal to the tick's, bit for
//! bit; the flush period; what a torn last write leaves.

use super::csv::tick_header;
use super::*;
use crate::arm::{ArmModel, Payload};
use crate::control::{Controller, ControllerConfig, EventKind};
use crate::experiment::{run_scheduled, Move, Run, RunOptions, Tick};
use crate::sim::{Plant, PlantConfig};
use std::path::{Path, PathBuf};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn setup() -> (Plant, Controller) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 11).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut c = ControllerConfig::paper();
    c.supervisor.replan_latency = 0.02;
    (plant, Controller::new(arm, c).unwrap())
}

fn target() -> [f64; 6] {
    let d = 10f64.to_radians();
    [Q0[0] + d, Q0[1] + d, Q0[2] + d, 0.0, 0.0, 0.0]
}

/// The paper's move, `max_duration` s long at most, recorded into `sink`; also returns every
/// tick and event as the loop gave them.
fn logged_run<S: RunSink>(
    sink: S,
    policy: FlushPolicy,
    max_duration: f64,
    finish: bool,
) -> (Run, Recorder<S>) {
    let (mut plant, mut ctl) = setup();
    let mut rec = Recorder::new(sink, policy);
    let mut run = Run {
        dof: 6,
        ..Run::default()
    };
    let events = run_scheduled(
        &mut plant,
        &mut ctl,
        &[Move::to(&target())],
        &[],
        &RunOptions {
            max_duration,
            settle: Some(0.2),
        },
        |t, ev| {
            run.ticks.push(*t);
            rec.record(t, ev).map(|_| ()).map_err(|e| e.to_string())
        },
    )
    .unwrap();
    run.events = events;
    if finish {
        rec.flush().unwrap();
    }
    (run, rec)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armctl-log-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn header() -> LogHeader {
    LogHeader::new(&ArmModel::vicarm(), 1e-3).with("scenario", "unit test")
}

fn csv_rows(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.split_inclusive('\n');
    let head = lines.next().unwrap().trim_end().to_string();
    let rows = lines
        .filter(|l| l.ends_with('\n'))
        .map(|l| l.trim_end().split(',').map(str::to_string).collect())
        .collect();
    (head, rows)
}

fn parse(cell: &str) -> f64 {
    match cell {
        "nan" => f64::NAN,
        c => c.parse().unwrap_or_else(|_| panic!("not a number: {c:?}")),
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Every cell of ticks.csv reads back to the bits of the tick it logs, in the column its header
/// names (catches a column order that differs from the header, a lossy number format, a
/// dropped or repeated row, and the wrong sign of the tracking error).
#[test]
fn csv_ticks_read_back_exactly() {
    let dir = tmp("csv");
    let sink = CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header()).unwrap();
    let (run, rec) = logged_run(sink, FlushPolicy::default(), 1.5, false);
    rec.finish().unwrap();
    let (head, rows) = csv_rows(&dir.join("ticks.csv"));
    assert_eq!(head, tick_header(&[JointKind::Revolute; 6]));
    assert!(head.starts_with("tick,t [s],t_meas [s],state ["));
    assert!(
        head.contains(",q_meas_0 [rad],")
            && head.contains(",tau_cmd_5 [N*m],")
            && head.contains(",qdd_plan_2 [rad/s^2],")
    );
    let names: Vec<&str> = head.split(',').collect();
    assert_eq!(names.len(), 5 + 9 * 6);
    assert_eq!(rows.len(), run.ticks.len());
    let col = |name: &str| {
        names
            .iter()
            .position(|n| n.starts_with(name))
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    for (k, (row, t)) in rows.iter().zip(&run.ticks).enumerate() {
        assert_eq!(row.len(), names.len());
        assert_eq!(row[0], k.to_string());
        assert!(same(parse(&row[1]), t.time) && same(parse(&row[2]), t.measurement_time));
        assert_eq!(row[3], state_code(t.state).to_string());
        assert_eq!(row[4], if t.switched { "1" } else { "0" });
        for j in 0..6 {
            let at = |q: &str| parse(&row[col(&format!("{q}_{j} "))]);
            assert!(same(at("q_meas"), t.measured_position[j]));
            assert!(same(at("qd_meas"), t.measured_velocity[j]));
            assert!(same(at("q_plan"), t.reference[j].position));
            assert!(same(at("qd_plan"), t.reference[j].velocity));
            assert!(same(at("qdd_plan"), t.reference[j].acceleration));
            assert!(same(
                at("e_pos"),
                t.reference[j].position - t.measured_position[j]
            ));
            assert!(same(at("e_int"), t.integrated_error[j]));
            assert!(same(at("tau_cmd"), t.command[j]));
            assert!(same(at("sat"), t.saturation[j]));
        }
    }
    // the run moved, alarmed and replanned: the log holds more than rest
    assert!(run.ticks.iter().any(|t| t.state == ControlState::Hovering));
    let _ = std::fs::remove_dir_all(&dir);
}

/// events.csv has one row per event with its time, tick, kind, move, joint and JSON fields
/// that say what the event says (catches unescaped quotes, a joint in the wrong column, a tick
/// number that is not the tick the event was raised in).
#[test]
fn csv_events_read_back() {
    let dir = tmp("csv-events");
    let sink = CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header()).unwrap();
    let (run, rec) = logged_run(sink, FlushPolicy::default(), 1.5, false);
    rec.finish().unwrap();
    let text = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t [s],tick,kind,move_id,joint,fields [JSON; SI units]"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), run.events.len());
    assert!(run
        .events
        .iter()
        .any(|e| matches!(e.kind, EventKind::Alarm { .. })));
    for (row, e) in rows.iter().zip(&run.events) {
        // six cells: the JSON is the quoted last one
        let (plain, quoted) = row.split_once(",\"").unwrap();
        let cells: Vec<&str> = plain.split(',').collect();
        assert_eq!(cells.len(), 5, "{row}");
        assert!(same(parse(cells[0]), e.time));
        let tick: usize = cells[1].parse().unwrap();
        assert!(
            same(run.ticks[tick].time, e.time),
            "event at {} logged with tick {tick}",
            e.time
        );
        assert_eq!(cells[2], e.kind.name());
        let json: serde_json::Value =
            serde_json::from_str(&quoted.strip_suffix('"').unwrap().replace("\"\"", "\"")).unwrap();
        match e.kind {
            EventKind::Alarm {
                move_id,
                joint,
                eased,
                estimate,
                ..
            } => {
                assert_eq!(cells[3], move_id.to_string());
                assert_eq!(cells[4], joint.to_string());
                assert_eq!(json["eased"].as_f64().unwrap().to_bits(), eased.to_bits());
                let (key, v) = match estimate {
                    crate::control::Estimate::Slope(s) => ("slope", s),
                    crate::control::Estimate::Speed(s) => ("speed", s),
                    crate::control::Estimate::TimeScale(s) => ("time_scale", s),
                };
                assert_eq!(json[key].as_f64().unwrap().to_bits(), v.to_bits());
            }
            EventKind::Replan {
                new_time_to_go,
                relaxed,
                ..
            } => {
                assert_eq!(cells[4], "");
                assert_eq!(
                    json["new_time_to_go"].as_f64().unwrap().to_bits(),
                    new_time_to_go.to_bits()
                );
                let r: Vec<bool> = json["relaxed"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|b| b.as_bool().unwrap())
                    .collect();
                assert_eq!(r, relaxed[..6]);
            }
            EventKind::Arrival {
                joint,
                position_error,
                ..
            } => {
                assert_eq!(cells[4], joint.to_string());
                assert_eq!(
                    json["position_error"].as_f64().unwrap().to_bits(),
                    position_error.to_bits()
                );
            }
            EventKind::Hover { duration } => {
                assert_eq!(json["duration"].as_f64().unwrap(), duration)
            }
            _ => {}
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

struct Message {
    topic: String,
    sequence: u32,
    log_time: u64,
    json: serde_json::Value,
}

/// The file up to the end of its last whole record: what a reader that reads a record whole
/// before it uses it (Python's `NonSeekingReader` with its CRC check) sees of a torn file.
fn whole_records(bytes: &[u8]) -> &[u8] {
    let mut end = 8;
    while end + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[end + 1..end + 9].try_into().unwrap()) as usize;
        match (end + 9).checked_add(len) {
            Some(next) if next <= bytes.len() => end = next,
            _ => break,
        }
    }
    if bytes.len() == end + 8 {
        end += 8; // the closing magic of a finished file
    }
    &bytes[..end.min(bytes.len())]
}

/// Messages read front to back, as a reader without the summary does, chunk CRCs checked;
/// stops at the first record that does not read (a torn end).
fn mcap_messages(bytes: &[u8]) -> (Vec<Message>, bool) {
    let mut out = Vec::new();
    let mut clean = true;
    match ::mcap::MessageStream::new_with_options(
        whole_records(bytes),
        ::mcap::read::Options::ValidateChunkCrcs.into(),
    ) {
        Ok(stream) => {
            for m in stream {
                match m {
                    Ok(m) => out.push(Message {
                        topic: m.channel.topic.clone(),
                        sequence: m.sequence,
                        log_time: m.log_time,
                        json: serde_json::from_slice(&m.data).expect("whole JSON"),
                    }),
                    Err(_) => {
                        clean = false;
                        break;
                    }
                }
            }
        }
        Err(_) => clean = false,
    }
    (out, clean)
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// The MCAP file has the JSON-schema channels, one message per tick on each, with the tick's
/// values bit for bit and its time in ns; the events on /events; and, finished, a summary
/// (catches a wrong encoding name, a channel that skips ticks, a log time in s, arrays in the
/// wrong field).
#[test]
fn mcap_reads_back_exactly() {
    let dir = tmp("mcap");
    let path = dir.join("run.mcap");
    let sink = McapSink::create(&path, &header()).unwrap();
    let (run, rec) = logged_run(sink, FlushPolicy::default(), 1.5, false);
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = ::mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a finished file has a summary");
    let topics: Vec<(&str, &str, &str)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (c.topic.as_str(), s.name.as_str(), s.encoding.as_str())
        })
        .collect();
    for (topic, schema) in [
        ("/joint_state", "armctl.JointState"),
        ("/setpoint", "armctl.Setpoint"),
        ("/tracking_error", "armctl.TrackingError"),
        ("/command", "armctl.Command"),
        ("/events", "armctl.Event"),
    ] {
        assert!(
            topics.contains(&(topic, schema, "jsonschema")),
            "{topic}: {topics:?}"
        );
    }
    assert!(summary
        .channels
        .values()
        .all(|c| c.message_encoding == "json"));
    for c in summary.channels.values() {
        let s: serde_json::Value =
            serde_json::from_slice(&c.schema.as_ref().unwrap().data).unwrap();
        assert_eq!(s["type"], "object");
        assert_eq!(s["title"], c.schema.as_ref().unwrap().name.as_str());
    }
    let stats = summary.stats.as_ref().unwrap();
    // four per tick, one per event, the arm's description, and its link poses every 10th tick
    assert_eq!(
        stats.message_count as usize,
        4 * run.ticks.len() + run.events.len() + 1 + run.ticks.len().div_ceil(10)
    );
    let (msgs, clean) = mcap_messages(&bytes);
    assert!(clean);
    let on = |topic: &str| msgs.iter().filter(|m| m.topic == topic).collect::<Vec<_>>();
    let (js, sp, te, cm) = (
        on("/joint_state"),
        on("/setpoint"),
        on("/tracking_error"),
        on("/command"),
    );
    for ch in [&js, &sp, &te, &cm] {
        assert_eq!(ch.len(), run.ticks.len());
    }
    for (k, t) in run.ticks.iter().enumerate() {
        let ns = (t.time * 1e9).round() as u64;
        for ch in [&js, &sp, &te, &cm] {
            assert_eq!(ch[k].json["tick"].as_u64().unwrap() as usize, k);
            assert_eq!(ch[k].sequence as usize, k);
            assert_eq!(ch[k].log_time, ns);
            assert!(same(ch[k].json["t"].as_f64().unwrap(), t.time));
        }
        let ok = |v: &serde_json::Value, want: &dyn Fn(usize) -> f64| {
            f64s(v).iter().enumerate().all(|(j, x)| same(*x, want(j)))
                && v.as_array().unwrap().len() == 6
        };
        assert!(ok(&js[k].json["position"], &|j| t.measured_position[j]));
        assert!(ok(&js[k].json["velocity"], &|j| t.measured_velocity[j]));
        assert!(same(
            js[k].json["t_meas"].as_f64().unwrap(),
            t.measurement_time
        ));
        assert!(ok(&sp[k].json["position"], &|j| t.reference[j].position));
        assert!(ok(&sp[k].json["velocity"], &|j| t.reference[j].velocity));
        assert!(ok(&sp[k].json["acceleration"], &|j| t.reference[j]
            .acceleration));
        assert_eq!(sp[k].json["state"], t.state.as_str());
        assert_eq!(sp[k].json["switched"], t.switched);
        assert!(ok(&te[k].json["position"], &|j| t.reference[j].position
            - t.measured_position[j]));
        assert!(ok(&te[k].json["integrated"], &|j| t.integrated_error[j]));
        assert!(ok(&cm[k].json["effort"], &|j| t.command[j]));
        assert!(ok(&cm[k].json["saturation"], &|j| t.saturation[j]));
    }
    let ev = on("/events");
    assert_eq!(ev.len(), run.events.len());
    for (m, e) in ev.iter().zip(&run.events) {
        assert_eq!(m.json["kind"], e.kind.name());
        assert!(same(m.json["t"].as_f64().unwrap(), e.time));
        assert!(m.json["fields"].is_object());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Tick count of the last whole flush read back from an unfinished pair of files.
fn read_unfinished(dir: &Path) -> (usize, usize) {
    let (_, rows) = csv_rows(&dir.join("ticks.csv"));
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k.to_string(), "rows are contiguous from 0");
        assert_eq!(r.len(), 5 + 9 * 6, "no torn row");
    }
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let (msgs, clean) = mcap_messages(&bytes);
    assert!(!clean, "an unfinished file has no footer");
    let per_topic: Vec<usize> = Channel::ALL
        .iter()
        .map(|c| msgs.iter().filter(|m| m.topic == c.topic()).count())
        .collect();
    assert!(
        per_topic.iter().all(|&n| n == per_topic[0]),
        "{per_topic:?}"
    );
    for c in Channel::ALL {
        for (k, m) in msgs.iter().filter(|m| m.topic == c.topic()).enumerate() {
            assert_eq!(m.json["tick"].as_u64().unwrap() as usize, k);
        }
    }
    (rows.len(), per_topic[0])
}

/// Before `finish`, the files hold exactly the ticks of the last flush, every 100 ticks:
/// 1234 ticks leave 1200 (catches a sink that writes through between flushes, which a kill
/// would tear, and one that holds everything back until the end).
#[test]
fn an_unfinished_log_holds_every_tick_to_the_last_flush() {
    let dir = tmp("flush");
    let sinks = (
        CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header()).unwrap(),
        McapSink::create(dir.join("run.mcap"), &header()).unwrap(),
    );
    let policy = FlushPolicy {
        ticks: 100,
        wall: std::time::Duration::from_secs(3600),
    };
    let (mut plant, mut ctl) = setup();
    let mut rec = Recorder::new(sinks, policy);
    let opts = RunOptions {
        max_duration: 1.234,
        settle: None,
    };
    run_scheduled(
        &mut plant,
        &mut ctl,
        &[Move::to(&target())],
        &[],
        &opts,
        |t, ev| rec.record(t, ev).map(|_| ()).map_err(|e| e.to_string()),
    )
    .unwrap();
    assert_eq!(rec.ticks(), 1234);
    assert_eq!(rec.flushed_ticks(), 1200);
    assert_eq!(read_unfinished(&dir), (1200, 1200));
    // what a kill during the next flush's write would leave: its first bytes only
    let mcap = std::fs::read(dir.join("run.mcap")).unwrap();
    let csv = std::fs::read(dir.join("ticks.csv")).unwrap();
    rec.flush().unwrap();
    let mcap_all = std::fs::read(dir.join("run.mcap")).unwrap();
    let csv_all = std::fs::read(dir.join("ticks.csv")).unwrap();
    assert!(mcap_all.len() > mcap.len() && csv_all.len() > csv.len());
    assert_eq!(read_unfinished(&dir), (1234, 1234));
    for cut in [1usize, 9, 40, 1000, 5000] {
        for (name, whole, before) in [
            ("run.mcap", &mcap_all, &mcap),
            ("ticks.csv", &csv_all, &csv),
        ] {
            let n = (before.len() + cut).min(whole.len() - 1);
            std::fs::write(dir.join(name), &whole[..n]).unwrap();
        }
        // a CSV write cut short may end on whole rows after the last flush's; an MCAP chunk
        // is whole or not at all
        let (rows, ticks) = read_unfinished(&dir);
        assert!(
            (1200..1234).contains(&rows) && ticks == 1200,
            "cut {cut} bytes into the last flush: {rows} rows, {ticks} ticks"
        );
    }
    drop(rec);
    let _ = std::fs::remove_dir_all(&dir);
}

/// With a zero wall period every tick is flushed (catches a wall clock that is never looked at).
#[test]
fn the_wall_clock_flushes_too() {
    let dir = tmp("wall");
    let sink = CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header()).unwrap();
    let policy = FlushPolicy {
        ticks: 1_000_000,
        wall: std::time::Duration::ZERO,
    };
    let (run, rec) = logged_run(sink, policy, 0.05, false);
    assert_eq!(rec.flushed_ticks() as usize, run.ticks.len());
    let (_, rows) = csv_rows(&dir.join("ticks.csv"));
    assert_eq!(rows.len(), run.ticks.len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A prismatic joint's columns are in m, m/s, m/s², N (the Stanford arm's third joint).
#[test]
fn units_follow_the_joint_kind() {
    let h = LogHeader::new(&ArmModel::stanford(), 1e-3);
    assert_eq!(h.joint_kinds[2], JointKind::Prismatic);
    let line = tick_header(&h.joint_kinds);
    for col in [
        "q_meas_2 [m]",
        "qd_plan_2 [m/s]",
        "qdd_plan_2 [m/s^2]",
        "tau_cmd_2 [N]",
        "e_int_2 [m]",
        "q_meas_1 [rad]",
        "tau_cmd_1 [N*m]",
        "sat_2 [1]",
    ] {
        assert!(
            line.split(',').any(|c| c == col),
            "{col} missing from {line}"
        );
    }
    let s = super::mcap::channel_schema(Channel::Command, &h.joint_kinds);
    assert!(s["properties"]["effort"]["description"]
        .as_str()
        .unwrap()
        .contains("N*m, N*m, N, N*m"));
}

/// A header with no joints is refused, and a finished sink takes nothing more.
#[test]
fn bad_uses_are_errors() {
    let dir = tmp("bad");
    let mut h = header();
    h.joint_kinds.clear();
    assert!(matches!(
        CsvSink::create(dir.join("a.csv"), dir.join("b.csv"), &h),
        Err(LogError::JointCount { got: 0, .. })
    ));
    assert!(matches!(
        McapSink::create(dir.join("a.mcap"), &h),
        Err(LogError::JointCount { got: 0, .. })
    ));
    let mut s = McapSink::create(dir.join("c.mcap"), &header()).unwrap();
    s.finish().unwrap();
    let t = crate::experiment::Tick {
        time: 0.0,
        measurement_time: 0.0,
        measured_position: [0.0; crate::MAX_DOF],
        measured_velocity: [0.0; crate::MAX_DOF],
        reference: [Default::default(); crate::MAX_DOF],
        integrated_error: [0.0; crate::MAX_DOF],
        command: [0.0; crate::MAX_DOF],
        saturation: [0.0; crate::MAX_DOF],
        state: ControlState::Idle,
        switched: false,
        link_position: [0.0; crate::MAX_DOF],
        link_velocity: [0.0; crate::MAX_DOF],
        motor_position: [0.0; crate::MAX_DOF],
        motor_velocity: [0.0; crate::MAX_DOF],
        drive_torque: [0.0; crate::MAX_DOF],
    };
    assert!(matches!(s.tick(0, &t), Err(LogError::Finished)));
    assert!(matches!(
        CsvSink::create(dir.join("no/such\0/x.csv"), dir.join("e.csv"), &header()),
        Err(LogError::Io { .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sink driven tick by tick without a recorder writes the same bytes as through one (which
/// formats the numbers once for both sinks): catches text shared wrongly between sinks, or a
/// stale text reused.
#[test]
fn sinks_alone_write_what_they_write_together() {
    let dir = tmp("alone");
    let (run, rec) = logged_run(
        (
            CsvSink::create(dir.join("a.csv"), dir.join("ae.csv"), &header()).unwrap(),
            McapSink::create(dir.join("a.mcap"), &header()).unwrap(),
        ),
        FlushPolicy::default(),
        0.4,
        false,
    );
    rec.finish().unwrap();
    let mut csv = CsvSink::create(dir.join("b.csv"), dir.join("be.csv"), &header()).unwrap();
    let mut mcap = McapSink::create(dir.join("b.mcap"), &header()).unwrap();
    let mut e = 0;
    for (k, t) in run.ticks.iter().enumerate() {
        csv.tick(k as u64, t).unwrap();
        mcap.tick(k as u64, t).unwrap();
        while e < run.events.len() && run.events[e].time <= t.time {
            csv.event(k as u64, &run.events[e]).unwrap();
            mcap.event(k as u64, &run.events[e]).unwrap();
            e += 1;
        }
        if (k + 1) % 100 == 0 {
            csv.flush().unwrap();
            mcap.flush().unwrap();
        }
    }
    csv.finish().unwrap();
    mcap.finish().unwrap();
    let read = |n: &str| std::fs::read(dir.join(n)).unwrap();
    assert_eq!(read("a.csv"), read("b.csv"));
    assert_eq!(read("ae.csv"), read("be.csv"));
    let (a, _) = mcap_messages(&read("a.mcap"));
    let (b, _) = mcap_messages(&read("b.mcap"));
    assert_eq!(a.len(), b.len());
    assert!(a
        .iter()
        .zip(&b)
        .all(|(x, y)| x.topic == y.topic && x.json == y.json && x.log_time == y.log_time));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tick's text holds, for each quantity, what [`Quantity::value`] reads (catches the
/// direct reads of `TickText::fill` drifting from the table's order).
#[test]
fn tick_text_follows_the_quantity_table() {
    struct Nothing;
    impl RunSink for Nothing {
        fn tick(&mut self, _: u64, _: &Tick) -> Result<(), LogError> {
            Ok(())
        }
        fn event(&mut self, _: u64, _: &crate::control::Event) -> Result<(), LogError> {
            Ok(())
        }
        fn flush(&mut self) -> Result<(), LogError> {
            Ok(())
        }
        fn finish(&mut self) -> Result<(), LogError> {
            Ok(())
        }
    }
    let (run, _) = logged_run(Nothing, FlushPolicy::default(), 0.3, false);
    let t = run
        .ticks
        .iter()
        .find(|t| t.state == ControlState::Moving)
        .unwrap();
    let mut text = TickText::default();
    text.fill(t, 6);
    for (q, quantity) in QUANTITIES.iter().enumerate() {
        for j in 0..6 {
            let mut a = Vec::new();
            text.cell(q, j).csv(&mut a);
            let mut b = Vec::new();
            super::json::f64_csv(&mut b, quantity.value(t, j));
            assert_eq!(a, b, "{} joint {j}", quantity.column);
        }
    }
}

/// Feeds a recorded run to `record` tick by tick with each tick's events.
fn replay(run: &Run, mut record: impl FnMut(&Tick, &[Event])) {
    let mut e = 0;
    for t in &run.ticks {
        let from = e;
        while e < run.events.len() && run.events[e].time <= t.time {
            e += 1;
        }
        record(t, &run.events[from..e]);
    }
}

/// A background recorder writes the very bytes a recorder in the loop writes, flushed after the
/// same ticks, also when the loop outruns the writer and waits on a full queue (fed a recorded
/// run as fast as it goes, into a queue of four): catches a tick or event lost or reordered
/// in the queue, an event attached to the wrong tick, a flush point that moved, and a finish
/// that does not wait for the queue to drain.
#[test]
fn a_background_recorder_writes_what_the_loop_would() {
    let dir = tmp("background");
    let policy = FlushPolicy {
        ticks: 100,
        wall: Duration::from_secs(3600),
    };
    let (run, rec) = logged_run(
        (
            CsvSink::create(dir.join("a.csv"), dir.join("ae.csv"), &header()).unwrap(),
            McapSink::create(dir.join("a.mcap"), &header()).unwrap(),
        ),
        policy,
        0.6,
        false,
    );
    rec.finish().unwrap();
    assert!(
        run.events.len() >= 3,
        "the paper's move raises events: {}",
        run.events.len()
    );
    for (name, capacity) in [("b", 4), ("c", DEFAULT_QUEUE)] {
        let sinks = (
            CsvSink::create(
                dir.join(format!("{name}.csv")),
                dir.join(format!("{name}e.csv")),
                &header(),
            )
            .unwrap(),
            McapSink::create(dir.join(format!("{name}.mcap")), &header()).unwrap(),
        );
        let mut bg = BackgroundRecorder::with_queue(sinks, policy, capacity).unwrap();
        replay(&run, |t, ev| bg.record(t, ev).unwrap());
        assert_eq!(bg.ticks(), run.ticks.len() as u64);
        if capacity == 4 {
            assert!(
                bg.waits() > 0,
                "a queue of four never filled: the wait path went untried"
            );
        }
        bg.finish().unwrap();
        let read = |n: &str| std::fs::read(dir.join(n)).unwrap();
        for (a, b) in [
            ("a.csv", format!("{name}.csv")),
            ("ae.csv", format!("{name}e.csv")),
            ("a.mcap", format!("{name}.mcap")),
        ] {
            assert!(read(a) == read(&b), "{b} differs from {a}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sink that fails at a given tick.
#[derive(Debug)]
struct FailingSink {
    at: u64,
}

impl RunSink for FailingSink {
    fn tick(&mut self, index: u64, _: &Tick) -> Result<(), LogError> {
        if index >= self.at {
            return Err(LogError::Io {
                path: "full-disk".into(),
                source: std::io::Error::other("no space left on device"),
            });
        }
        Ok(())
    }
    fn event(&mut self, _: u64, _: &Event) -> Result<(), LogError> {
        Ok(())
    }
    fn flush(&mut self) -> Result<(), LogError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}

/// The writer's failure reaches the loop: a later `record`, or `finish`, returns the sink's
/// own error (catches an error swallowed on the writer thread, and a loop that hangs on a
/// queue no one empties any more).
#[test]
fn a_background_writer_failure_is_returned() {
    let (run, _) = logged_run(
        FailingSink { at: u64::MAX },
        FlushPolicy::default(),
        0.3,
        false,
    );
    let mut bg =
        BackgroundRecorder::with_queue(FailingSink { at: 50 }, FlushPolicy::default(), 8).unwrap();
    let mut first = None;
    replay(&run, |t, ev| {
        if first.is_none() {
            first = bg.record(t, ev).err();
        }
    });
    let err = match first {
        Some(e) => e,
        None => bg.finish().expect_err("the sink failed at tick 50"),
    };
    assert!(err.to_string().contains("no space left on device"), "{err}");
}

/// One `/tf` message's transforms as (parent, child, pose), and its timestamp in ns.
fn transforms(
    json: &serde_json::Value,
) -> (Vec<(String, String, nalgebra::Isometry3<f64>)>, Vec<u64>) {
    let mut out = Vec::new();
    let mut stamps = Vec::new();
    for t in json["transforms"].as_array().unwrap() {
        let (tr, r) = (&t["translation"], &t["rotation"]);
        let f = |v: &serde_json::Value| v.as_f64().unwrap();
        let rotation = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f(&r["w"]),
            f(&r["x"]),
            f(&r["y"]),
            f(&r["z"]),
        ));
        let pose = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(f(&tr["x"]), f(&tr["y"]), f(&tr["z"])),
            rotation,
        );
        out.push((
            t["parent_frame_id"].as_str().unwrap().to_string(),
            t["child_frame_id"].as_str().unwrap().to_string(),
            pose,
        ));
        stamps.push(
            t["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
                + t["timestamp"]["nsec"].as_u64().unwrap(),
        );
    }
    (out, stamps)
}

/// The MCAP file carries the arm for Foxglove: the URDF as an attachment and a
/// `/robot_description` message, both reading back to the model's kinematics; `/tf` every 10th
/// tick from tick 0 with the chain world → base → link_0 … → flange, whose composition is the
/// link poses at the tick's true positions (catches transforms composed in the other order, a
/// quaternion written w first, the measured positions used where the true ones are logged, a
/// timestamp in s, another decimation); `transforms_every = 0` and no model write none.
#[test]
fn mcap_carries_the_arm_for_foxglove() {
    use crate::arm::kinematics::link_poses;
    let dir = tmp("foxglove");
    let path = dir.join("run.mcap");
    let (run, rec) = logged_run(
        McapSink::create(&path, &header()).unwrap(),
        FlushPolicy::default(),
        0.5,
        false,
    );
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
    let schemas: Vec<(&str, &str)> = summary
        .channels
        .values()
        .map(|c| (c.topic.as_str(), c.schema.as_ref().unwrap().name.as_str()))
        .collect();
    assert!(
        schemas.contains(&("/tf", "foxglove.FrameTransforms"))
            && schemas.contains(&("/robot_description", "std_msgs/String")),
        "{schemas:?}"
    );
    assert_eq!(summary.attachment_indexes.len(), 1);
    let index = &summary.attachment_indexes[0];
    assert_eq!(
        (index.name.as_str(), index.media_type.as_str()),
        ("robot_description.urdf", "application/xml")
    );
    let attached = ::mcap::read::attachment(&bytes, index).unwrap();
    let urdf = std::str::from_utf8(&attached.data).unwrap().to_string();
    let arm = ArmModel::vicarm();
    let back = ArmModel::from_urdf_str(&urdf).unwrap();
    let (msgs, clean) = mcap_messages(&bytes);
    assert!(clean);
    let desc: Vec<&Message> = msgs
        .iter()
        .filter(|m| m.topic == "/robot_description")
        .collect();
    assert_eq!(desc.len(), 1);
    assert_eq!(
        (desc[0].json["data"].as_str().unwrap(), desc[0].log_time),
        (urdf.as_str(), 0)
    );
    let tf: Vec<&Message> = msgs.iter().filter(|m| m.topic == "/tf").collect();
    assert_eq!(tf.len(), run.ticks.len().div_ceil(10));
    let mut poses = [nalgebra::Isometry3::identity(); crate::MAX_DOF];
    let mut chain = vec!["world".to_string(), "base".to_string()];
    chain.extend((0..6).map(|j| format!("link_{j}")));
    chain.push("flange".into());
    let mut differ = false;
    for (m, k) in tf.iter().zip((0..run.ticks.len()).step_by(10)) {
        let t = &run.ticks[k];
        let ns = (t.time * 1e9).round() as u64;
        assert_eq!((m.sequence as usize, m.log_time), (k, ns));
        let (frames, stamps) = transforms(&m.json);
        assert!(stamps.iter().all(|s| *s == ns));
        let pairs: Vec<(&str, &str)> = frames
            .iter()
            .map(|(p, c, _)| (p.as_str(), c.as_str()))
            .collect();
        let want: Vec<(&str, &str)> = chain
            .windows(2)
            .map(|w| (w[0].as_str(), w[1].as_str()))
            .collect();
        assert_eq!(pairs, want);
        let flange = link_poses(&arm, &t.link_position[..6], &mut poses).unwrap();
        let flange_back = link_poses(
            &back,
            &t.link_position[..6],
            &mut [nalgebra::Isometry3::identity(); crate::MAX_DOF],
        )
        .unwrap();
        let mut at = nalgebra::Isometry3::identity();
        for (i, (_, _, pose)) in frames.iter().enumerate() {
            at *= pose;
            let want = match i {
                0 => nalgebra::Isometry3::identity(),
                i if i <= 6 => poses[i - 1],
                _ => flange,
            };
            assert!(
                (at.translation.vector - want.translation.vector).norm() < 1e-12,
                "tick {k}, frame {i}"
            );
            assert!(
                (at.rotation.to_rotation_matrix().matrix()
                    - want.rotation.to_rotation_matrix().matrix())
                .norm()
                    < 1e-12,
                "tick {k}, frame {i}"
            );
        }
        assert!((at.translation.vector - flange_back.translation.vector).norm() < 1e-9);
        differ |= t.link_position[..6] != t.measured_position[..6];
    }
    assert!(
        differ,
        "the true and measured positions never differ: the test would not tell them apart"
    );

    for (name, h) in [
        (
            "off",
            LogHeader {
                transforms_every: 0,
                ..header()
            },
        ),
        (
            "none",
            LogHeader {
                model: None,
                ..header()
            },
        ),
    ] {
        let path = dir.join(format!("{name}.mcap"));
        let (_, rec) = logged_run(
            McapSink::create(&path, &h).unwrap(),
            FlushPolicy::default(),
            0.1,
            false,
        );
        rec.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(
            summary.channels.values().all(|c| c.topic != "/tf"),
            "{name}"
        );
        assert_eq!(
            summary.attachment_indexes.len(),
            usize::from(name == "off"),
            "{name}"
        );
        assert_eq!(
            summary
                .channels
                .values()
                .any(|c| c.topic == "/robot_description"),
            name == "off",
            "{name}"
        );
    }
    let wrong = LogHeader {
        model: Some(ArmModel::puma560_modified()),
        joint_kinds: vec![crate::arm::JointKind::Revolute; 5],
        ..header()
    };
    assert!(matches!(
        McapSink::create(dir.join("wrong.mcap"), &wrong),
        Err(LogError::ModelJoints {
            header: 5,
            model: 6
        })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The test arm `arm6.urdf` with more than a chain: a camera fixed off the shoulder, a finger on
/// a prismatic joint off the last link (locked at zero with the tip named `tool0`), and, with
/// `world_root`, a root link called `world` fixed to `base_link`.
fn branched_urdf(world_root: bool) -> String {
    let extra = r#"
  <link name="camera"/>
  <joint name="camera_mount" type="fixed">
    <parent link="shoulder_link"/><child link="camera"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.3 -1.2 2.0"/>
  </joint>
  <link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="finger_slide" type="prismatic">
    <parent link="wrist_3_link"/><child link="finger"/>
    <origin xyz="0.01 0.02 0.03" rpy="0 0.4 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.02" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
"#;
    let world = r#"
  <link name="world"/>
  <joint name="bolted" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0.3 0.1 0.8" rpy="0 0 1.0"/>
  </joint>
"#;
    let text = include_str!("../../tests/data/arm6.urdf");
    text.replace(
        "</robot>",
        &format!("{extra}{}</robot>", if world_root { world } else { "" }),
    )
}

/// Each link's pose in the root link at the joint positions `q` (the chain's joints by name,
/// any other at 0), walked through the URDF's joints apart from the model: origin
/// `Rz(yaw)·Ry(pitch)·Rx(roll)` at xyz, then the joint's motion about (along) its axis.
fn urdf_poses(
    text: &str,
    model: &ArmModel,
    q: &[f64],
) -> std::collections::HashMap<String, nalgebra::Isometry3<f64>> {
    use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
    let robot = urdf_rs::read_from_string(text).unwrap();
    let children: std::collections::HashSet<&str> =
        robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let root = robot
        .links
        .iter()
        .find(|l| !children.contains(l.name.as_str()))
        .unwrap();
    let mut out = std::collections::HashMap::from([(root.name.clone(), Isometry3::identity())]);
    while out.len() < robot.links.len() {
        for j in &robot.joints {
            let Some(parent) = out.get(&j.parent.link).copied() else {
                continue;
            };
            let [x, y, z] = j.origin.xyz.0;
            let [r, p, w] = j.origin.rpy.0;
            let about = |axis: Vector3<f64>, a: f64| {
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), a)
            };
            let origin = Isometry3::from_parts(
                Translation3::new(x, y, z),
                about(Vector3::z(), w) * about(Vector3::y(), p) * about(Vector3::x(), r),
            );
            let at = model
                .joints()
                .iter()
                .position(|m| m.name == j.name)
                .map_or(0.0, |i| q[i]);
            let axis = Vector3::from(j.axis.xyz.0).normalize();
            let motion = match j.joint_type {
                urdf_rs::JointType::Prismatic => {
                    Isometry3::translation(axis.x * at, axis.y * at, axis.z * at)
                }
                urdf_rs::JointType::Fixed => Isometry3::identity(),
                _ => Isometry3::from_parts(Translation3::identity(), about(axis, at)),
            };
            out.insert(j.child.link.clone(), parent * origin * motion);
        }
    }
    out
}

/// An arm read from URDF is logged as the user's own: the attachment and `/robot_description`
/// hold the text as given, byte for byte, and `/tf` has one transform per URDF joint from its
/// parent link to its child link (plus `world` → root, unless the root is `world`), fixed links
/// and the locked finger included, whose composition from `world` is each link's pose walked
/// through the URDF apart from the model. Catches the generated description or its frame names
/// used for a URDF arm, a fixed or off-chain link left out or hung on another parent, a frame
/// given two parents (`world` → `world`), and the off-chain links posed anywhere but at their
/// zero position on the body that carries them.
#[test]
fn mcap_carries_the_users_urdf() {
    let dir = tmp("users-urdf");
    let (run, _) = logged_run(
        CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header()).unwrap(),
        FlushPolicy::default(),
        0.3,
        true,
    );
    for world_root in [false, true] {
        let text = branched_urdf(world_root);
        let model = ArmModel::from_urdf_str_with_tip(&text, Some("tool0")).unwrap();
        assert_eq!(model.locked_joints(), ["finger_slide"]);
        let path = dir.join(format!("run-{world_root}.mcap"));
        let mut sink = McapSink::create(&path, &LogHeader::new(&model, 1e-3)).unwrap();
        for (k, t) in run.ticks.iter().enumerate() {
            sink.tick(k as u64, t).unwrap();
        }
        sink.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
        let attached = ::mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(std::str::from_utf8(&attached.data).unwrap(), text);
        let (msgs, clean) = mcap_messages(&bytes);
        assert!(clean);
        let desc: Vec<&Message> = msgs
            .iter()
            .filter(|m| m.topic == "/robot_description")
            .collect();
        assert_eq!(desc[0].json["data"].as_str().unwrap(), text);

        let robot = urdf_rs::read_from_string(&text).unwrap();
        let mut want_pairs: Vec<(String, String)> = robot
            .joints
            .iter()
            .map(|j| (j.parent.link.clone(), j.child.link.clone()))
            .collect();
        let root = if world_root { "world" } else { "base_link" };
        if !world_root {
            want_pairs.push(("world".into(), root.into()));
        }
        want_pairs.sort();
        let tf: Vec<&Message> = msgs.iter().filter(|m| m.topic == "/tf").collect();
        assert_eq!(tf.len(), run.ticks.len().div_ceil(10));
        for (m, k) in tf.iter().zip((0..run.ticks.len()).step_by(10)) {
            let (frames, _) = transforms(&m.json);
            let mut pairs: Vec<(String, String)> = frames
                .iter()
                .map(|(p, c, _)| (p.clone(), c.clone()))
                .collect();
            pairs.sort();
            assert_eq!(pairs, want_pairs, "world root {world_root}");
            let q = &run.ticks[k].link_position[..6];
            let want = urdf_poses(&text, &model, q);
            let parent: std::collections::HashMap<&str, (&str, nalgebra::Isometry3<f64>)> = frames
                .iter()
                .map(|(p, c, t)| (c.as_str(), (p.as_str(), *t)))
                .collect();
            for link in robot.links.iter().map(|l| l.name.as_str()) {
                let (mut at, mut pose) = (link, nalgebra::Isometry3::identity());
                while let Some((p, t)) = parent.get(at) {
                    pose = t * pose;
                    at = p;
                }
                assert_eq!(at, "world", "{link} does not hang from world");
                // the root sits at world's origin (or is world)
                let (got, w) = (pose, want[link]);
                assert!(
                    (got.translation.vector - w.translation.vector).norm() < 1e-12,
                    "tick {k}, {link}: {got} vs {w}"
                );
                assert!(
                    (got.rotation.to_rotation_matrix().matrix()
                        - w.rotation.to_rotation_matrix().matrix())
                    .norm()
                        < 1e-12,
                    "tick {k}, {link}"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model whose URDF source names a link that is none of its frames is refused on the way in
/// (catches a stored tree left unchecked, which the log's `/tf` would then hang frames on).
#[test]
fn a_urdf_source_naming_no_frame_is_refused() {
    // (a URDF arm's JSON cannot hold its infinite speed limits; a built-in arm's can)
    let mut json = serde_json::to_value(ArmModel::vicarm()).unwrap();
    if let Err(e) = serde_json::from_value::<ArmModel>(json.clone()) {
        panic!("{e}")
    }
    json["urdf_source"] = serde_json::json!({"text": "<robot/>", "root": "nowhere", "parents": []});
    let e = serde_json::from_value::<ArmModel>(json)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nowhere") && e.contains("no frame"), "{e}");
}

/// A fault's fields in the log are its `cause` (the snake-case name) and its `message` (the
/// text), the words Python's `Event` uses (catches the name written under `reason`, as it once
/// was, or the two swapped).
#[test]
fn a_faults_fields_are_its_cause_and_message() {
    use crate::control::FaultReason;
    let reason = FaultReason::NonFiniteMeasurement {
        joint: 1,
        quantity: "position",
        value: f64::NAN,
    };
    let mut out = Vec::new();
    super::json::event_fields_json(&EventKind::Fault { reason }, 6, &mut out);
    let fields: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(fields["cause"], "non_finite_measurement", "{fields}");
    assert_eq!(fields["message"].as_str().unwrap(), reason.to_string());
    assert!(fields.get("reason").is_none(), "{fields}");
}
