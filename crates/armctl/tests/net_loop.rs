//! The link end to end on 127.0.0.1 in one process: a `RobotServer` thread serving the plant, a
//! `Controller` fed by a `NetworkRobot`; and each end alone against a socket the test drives,
//! which sends it duplicated, replayed, out-of-order, corrupt and foreign packets.
//!
//! Judged by outcomes (where the arm ends, what was counted), not by timings: the machine may
//! be busy. The only time bounds are generous ones, named where they are used.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig};
use armctl::net::packet::{state_size, torque_size};
use armctl::net::{
    checksum, NetError, NetworkRobot, NetworkRobotConfig, RobotConfig, RobotReport, RobotServer,
    StatePacket, TorquePacket,
};
use armctl::signals::{JointVector, Robot};
use armctl::sim::{Plant, PlantConfig, SensorConfig};
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

const LOCAL: &str = "127.0.0.1:0";
/// Wall-time cap of any one loop here, far above what it needs (about 1.5 s): a loop that
/// never completes fails instead of hanging the suite.
const CAP: Duration = Duration::from_secs(20);

fn local() -> SocketAddr {
    LOCAL.parse().unwrap()
}

/// A server for `plant` in its own thread; its address, its stop flag and its thread.
fn serve(
    plant: Plant,
    config: RobotConfig,
) -> (
    SocketAddr,
    Arc<AtomicBool>,
    thread::JoinHandle<(RobotReport, Plant)>,
) {
    let mut server = RobotServer::bind(plant, local(), config).unwrap();
    let addr = server.local_addr().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let handle = thread::spawn(move || {
        let report = server.run(&flag).unwrap();
        (report, server.into_plant())
    });
    (addr, stop, handle)
}

struct Outcome {
    report: RobotReport,
    plant: Plant,
    stats: armctl::net::LinkStats,
    state: ControlState,
    ticks: u64,
}

/// A move of the VIC-ARM over the link at a 1 ms period, held for 0.3 s after the controller
/// says it holds at the target. The plant has its drives, friction and brakes but no backlash
/// and exact sensors, so that its true joints (link side) can be held within 1 mrad.
fn closed_loop(drop: f64) -> Outcome {
    closed_loop_with(RobotConfig {
        drop,
        seed: 11,
        ..RobotConfig::default()
    })
}

/// The same with the server's drop and delay injections as `robot` says.
fn closed_loop_with(robot: RobotConfig) -> Outcome {
    // one loop at a time: two would share the machine's two cores with everything else
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE.lock().unwrap_or_else(|e| e.into_inner());
    let arm = ArmModel::vicarm();
    let period = 1e-3;
    let plant = Plant::new(
        arm.clone(),
        PlantConfig {
            dt: period,
            backlash: false,
            sensors: SensorConfig::ideal(),
            ..PlantConfig::default()
        },
        5,
    )
    .unwrap();
    let (addr, stop, server) = serve(plant, robot);
    let mut net = NetworkRobotConfig::new(6, addr).with_period(Duration::from_secs_f64(period));
    // a busy machine may hold the loop back for tens of ms: lost only after 0.4 s of silence
    net.lost_after = 200;
    let mut robot = NetworkRobot::connect(net).unwrap();
    // generous staleness: a scheduling hiccup of under 100 ms is not a fault here
    let config = ControllerConfig {
        dt: period,
        stale_after: 0.1,
        ..ControllerConfig::default()
    };
    let mut ctl = Controller::new(arm, config).unwrap();
    let target = [0.2, 0.15, -0.1, 0.1, -0.05, 0.1];
    let (mut moved, mut held_since, mut ticks) = (false, None, 0u64);
    let began = Instant::now();
    while began.elapsed() < CAP {
        let m = robot.read().unwrap();
        let t = robot.now();
        let torque = ctl.update(t, &m).unwrap();
        if !moved {
            ctl.move_to(&target, None).unwrap();
            moved = true;
        }
        robot.write(&torque).unwrap();
        ticks += 1;
        match ctl.state() {
            ControlState::Holding if held_since.is_none() => held_since = Some(t),
            ControlState::Holding if t - held_since.unwrap() > 0.3 => break,
            ControlState::Fault => break,
            _ => {}
        }
    }
    stop.store(true, Ordering::Relaxed);
    let (report, plant) = server.join().unwrap();
    let q = &plant.state().position[..6];
    let off = q
        .iter()
        .zip(target)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let faults: Vec<String> = ctl
        .events()
        .filter(|e| e.kind.name() == "fault")
        .map(|e| format!("{:?}", e))
        .collect();
    assert!(
        off < 1e-3,
        "the arm ends {off} rad from the target ({:?}); controller {:?} {faults:?}; {:?}",
        q,
        ctl.state(),
        robot.stats()
    );
    Outcome {
        report,
        plant,
        stats: robot.stats(),
        state: ctl.state(),
        ticks,
    }
}

/// Catches: a server that does not apply the torques (the arm would not move), a robot that
/// answers with the wrong state or stamps measurements wrongly (the controller would fault on
/// staleness or time), a link that mixes up joints (the arm would go elsewhere).
#[test]
fn a_move_over_the_link_arrives() {
    let o = closed_loop(0.0);
    assert_eq!(o.state, ControlState::Holding);
    assert!(o.report.torques_applied > 500, "{:?}", o.report);
    assert_eq!(
        o.report.rejected.total()
            + o.report.duplicates
            + o.report.out_of_order
            + o.report.bad_answers,
        0,
        "{:?}",
        o.report
    );
    assert_eq!(
        o.stats.rejected.total() + o.stats.duplicates + o.stats.out_of_order,
        0,
        "{:?}",
        o.stats
    );
    assert_eq!(o.report.watchdog_trips, 0, "{:?}", o.report);
    assert!(!o.plant.state().brake_engaged[..6].contains(&true));
    assert_eq!(o.report.states_dropped, 0);
    eprintln!("no drops: {} ticks, {:?}", o.ticks, o.stats);
}

/// With 1 % of the state packets dropped by the server: the drops show as gaps the
/// controller's end counts as lost, and the move still arrives. Catches a link that stalls or
/// faults on a single missing packet, and a loss count that does not follow the sequence.
#[test]
fn a_move_arrives_with_one_percent_dropped() {
    let o = closed_loop(0.01);
    assert_eq!(o.state, ControlState::Holding);
    assert!(o.report.states_dropped > 0, "{:?}", o.report);
    // every drop before the last packet read is a gap; a few may fall after it
    assert!(
        o.stats.lost <= o.report.states_dropped,
        "{:?} {:?}",
        o.stats,
        o.report
    );
    assert!(
        o.stats.lost + 5 >= o.report.states_dropped,
        "{:?} {:?}",
        o.stats,
        o.report
    );
    eprintln!("1 % drops: {} ticks, {:?}", o.ticks, o.stats);
}

/// 5 % of the state packets held back 3 ms (three periods) by the server: each shows at the
/// controller's end first as a gap (counted lost) and then as a packet older than the newest
/// (counted out of order, not used), and the move still arrives. Catches a reader that takes
/// an old packet as new (the controller would see time go back and fault), and counts that do
/// not follow the sequence.
#[test]
fn a_move_arrives_with_packets_delayed_past_newer_ones() {
    let o = closed_loop_with(RobotConfig {
        delay: 0.05,
        delay_by: Duration::from_millis(3),
        seed: 12,
        ..RobotConfig::default()
    });
    assert_eq!(o.state, ControlState::Holding);
    let r = &o.report;
    assert!(
        r.states_delayed > 20 && r.delay_overflows == 0 && r.states_dropped == 0,
        "{r:?}"
    );
    let delivered = r.states_delayed - r.delayed_unsent;
    // those sent in the last few periods may come after the controller stopped reading
    assert!(
        o.stats.out_of_order <= delivered && o.stats.out_of_order + 5 >= delivered,
        "{:?} {r:?}",
        o.stats
    );
    assert!(
        o.stats.lost <= r.states_delayed && o.stats.lost + 5 >= r.states_delayed,
        "{:?} {r:?}",
        o.stats
    );
    assert_eq!(
        o.stats.rejected.total() + o.stats.duplicates,
        0,
        "{:?}",
        o.stats
    );
    eprintln!("5 % delayed 3 ms: {} ticks, {:?}", o.ticks, o.stats);
}

/// 5 % of the state packets held to the next period's start, just before the packet after
/// them: none lost or out of order, each counted late (a period over the best latency, past
/// the half period that counts as late). Catches lateness measured from arrival alone (it
/// would not see them) and a delayed packet counted lost.
#[test]
fn packets_delayed_within_a_period_are_counted_late_not_lost() {
    let o = closed_loop_with(RobotConfig {
        delay: 0.05,
        delay_by: Duration::ZERO,
        seed: 13,
        ..RobotConfig::default()
    });
    assert_eq!(o.state, ControlState::Holding);
    let r = &o.report;
    assert!(r.states_delayed > 20, "{r:?}");
    assert_eq!(
        (o.stats.lost, o.stats.out_of_order),
        (0, 0),
        "{:?}",
        o.stats
    );
    // every delayed packet is late; a busy machine makes a few others late too
    assert!(
        o.stats.late + 5 >= r.states_delayed - r.delayed_unsent,
        "{:?} {r:?}",
        o.stats
    );
    eprintln!(
        "5 % delayed to the next period: {} ticks, {:?}",
        o.ticks, o.stats
    );
}

fn send_state(fake: &UdpSocket, to: SocketAddr, sequence: u64, marker: f64) -> Vec<u8> {
    let p = JointVector::from_slice(&[marker; 6]).unwrap();
    let packet = StatePacket {
        sequence,
        time: sequence as f64 * 1e-3,
        position: p,
        velocity: JointVector::zeros(6).unwrap(),
        brakes: 0,
    };
    let mut b = vec![0u8; state_size(6)];
    packet.encode(&mut b).unwrap();
    fake.send_to(&b, to).unwrap();
    b
}

/// The controller's end against a robot the test plays: each bad packet counted under its
/// name and never returned; gaps counted lost, queued packets superseded by the newest; the
/// link reported lost after `lost_after` empty reads and found again; no allocation in
/// `read` or `write`. Catches a reader that returns a replayed or corrupt state, miscounts,
/// or never gives up.
#[test]
fn the_controller_end_refuses_and_counts_bad_state_packets() {
    let fake = UdpSocket::bind(local()).unwrap();
    fake.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let addr = fake.local_addr().unwrap();
    let mut config = NetworkRobotConfig::new(6, addr);
    config.lost_after = 3;
    config.read_timeout = Duration::from_millis(20);
    config.connect_timeout = Duration::from_secs(5);
    let connecting = thread::spawn(move || NetworkRobot::connect(config));
    let mut buf = [0u8; 512];
    let (len, peer) = fake.recv_from(&mut buf).unwrap();
    let hello = TorquePacket::decode(&buf[..len], 6).unwrap();
    assert_eq!(hello.answers, 0, "the first packet is a hello");
    send_state(&fake, peer, 1, 1.0);
    let mut robot = connecting.join().unwrap().unwrap();
    // drain the hellos sent while connecting
    fake.set_nonblocking(true).unwrap();
    while fake.recv_from(&mut buf).is_ok() {}
    fake.set_nonblocking(false).unwrap();

    send_state(&fake, peer, 2, 2.0);
    let m = robot.read().unwrap();
    assert_eq!(m.position[0], 2.0);
    let fresh_time = m.time;

    // duplicate, replay, corrupt, another arm, from a stranger: none of them is read
    let good = send_state(&fake, peer, 2, 20.0);
    send_state(&fake, peer, 1, 10.0);
    let mut corrupt = good.clone();
    corrupt[40] ^= 0x10;
    fake.send_to(&corrupt, peer).unwrap();
    let p5 = StatePacket {
        sequence: 9,
        time: 0.0,
        position: JointVector::zeros(5).unwrap(),
        velocity: JointVector::zeros(5).unwrap(),
        brakes: 0,
    };
    let mut five = vec![0u8; state_size(5)];
    p5.encode(&mut five).unwrap();
    fake.send_to(&five, peer).unwrap();
    fake.send_to(&good[..50], peer).unwrap();
    let stranger = UdpSocket::bind(local()).unwrap();
    send_state(&stranger, peer, 99, 99.0);
    let m = robot.read().unwrap();
    assert_eq!(m.position[0], 2.0, "the last good state, again");
    assert_eq!(
        m.time, fresh_time,
        "with its old time: the controller sees its age"
    );
    let s = robot.stats();
    assert_eq!(
        (
            s.duplicates,
            s.out_of_order,
            s.rejected.checksum,
            s.rejected.joint_count,
            s.rejected.size,
            s.foreign
        ),
        (1, 1, 1, 1, 1, 1),
        "{s:?}"
    );
    assert_eq!(s.timeouts, 1);

    // a gap of two, then two packets queued: the newest wins
    send_state(&fake, peer, 5, 5.0);
    assert_eq!(robot.read().unwrap().position[0], 5.0);
    send_state(&fake, peer, 7, 7.0);
    send_state(&fake, peer, 8, 8.0);
    thread::sleep(Duration::from_millis(5));
    assert_eq!(robot.read().unwrap().position[0], 8.0);
    let s = robot.stats();
    assert_eq!((s.lost, s.superseded, s.received), (3, 1, 5), "{s:?}");

    // the torques answer the state last read
    let before = counting_alloc::allocations();
    robot.write(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    let sent_alloc = counting_alloc::allocations() - before;
    let (len, _) = fake.recv_from(&mut buf).unwrap();
    assert_eq!(len, torque_size(6));
    let t = TorquePacket::decode(&buf[..len], 6).unwrap();
    assert_eq!((t.sequence, t.answers, t.torque[5]), (1, 8, 6.0));
    assert!(matches!(
        robot.write(&[f64::NAN; 6]),
        Err(NetError::Packet(_))
    ));
    assert!(matches!(
        robot.write(&[0.0; 5]),
        Err(NetError::Length {
            expected: 6,
            got: 5,
            ..
        })
    ));

    // silence: two old readings, then the link is lost, and stays lost until a packet comes
    let before = counting_alloc::allocations();
    assert_eq!(robot.read().unwrap().position[0], 8.0);
    assert_eq!(robot.read().unwrap().position[0], 8.0);
    let lost = robot.read().unwrap_err();
    assert!(
        matches!(lost, NetError::LinkLost { missing: 3, .. }),
        "{lost:?}"
    );
    assert!(matches!(
        robot.read(),
        Err(NetError::LinkLost { missing: 4, .. })
    ));
    let read_alloc = counting_alloc::allocations() - before;
    send_state(&fake, peer, 9, 9.0);
    assert_eq!(robot.read().unwrap().position[0], 9.0);
    assert_eq!(robot.stats().missing, 0);
    assert_eq!(robot.stats().link_lost, 2);
    assert_eq!(
        (sent_alloc, read_alloc),
        (0, 0),
        "read and write allocate nothing"
    );
    // a torque packet sent with no state read since would answer the same state again
    robot.set_brakes(true).unwrap();
    robot.write(&[0.0; 6]).unwrap();
    assert_eq!(
        robot.stats().withheld,
        1,
        "no torque is sent while the brakes are asked for"
    );
}

fn torque_bytes(sequence: u64, answers: u64, value: f64) -> Vec<u8> {
    let t = TorquePacket {
        sequence,
        answers,
        torque: JointVector::from_slice(&[value; 6]).unwrap(),
    };
    let mut b = vec![0u8; torque_size(6)];
    t.encode(&mut b).unwrap();
    b
}

/// The newest state packet waiting on `socket`, within 2 s.
fn latest_state(socket: &UdpSocket) -> StatePacket {
    let mut buf = [0u8; 512];
    socket.set_nonblocking(false).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_secs(2)))
        .unwrap();
    let (len, _) = socket.recv_from(&mut buf).unwrap();
    let mut last = StatePacket::decode(&buf[..len], 6).unwrap();
    socket.set_nonblocking(true).unwrap();
    while let Ok((len, _)) = socket.recv_from(&mut buf) {
        last = StatePacket::decode(&buf[..len], 6).unwrap();
    }
    last
}

/// The robot's end against a controller the test plays (a PUMA 560, which has brakes): only
/// the valid torque packets in sequence are applied, every other one counted under its name;
/// the brakes release on the first and the watchdog engages them when the packets stop,
/// within the watchdog time plus 100 ms of scheduling slack (and not before the watchdog time
/// less a period); packets after that are not applied.
#[test]
fn the_robot_end_refuses_and_counts_bad_torque_packets_and_its_watchdog_brakes() {
    let plant = Plant::new(
        ArmModel::puma560(),
        PlantConfig {
            dt: 1e-3,
            ..PlantConfig::default()
        },
        3,
    )
    .unwrap();
    assert!(
        plant.state().brake_engaged[0],
        "the PUMA's brakes hold at the start"
    );
    let config = RobotConfig {
        duration: Some(Duration::from_secs(10)),
        ..RobotConfig::default()
    };
    let (addr, stop, server) = serve(plant, config);
    let fake = UdpSocket::bind(local()).unwrap();
    fake.send_to(&torque_bytes(0, 0, 0.0), addr).unwrap();
    let s = latest_state(&fake);
    assert_ne!(s.brakes, 0, "braked until the first torque packet");
    let answer = s.sequence;
    // one valid command, then the bad ones
    fake.send_to(&torque_bytes(5, answer, 0.0), addr).unwrap();
    fake.send_to(&torque_bytes(5, answer, 50.0), addr).unwrap(); // duplicate
    fake.send_to(&torque_bytes(4, answer, 50.0), addr).unwrap(); // replayed, older
    fake.send_to(&torque_bytes(6, answer + 1_000_000, 50.0), addr)
        .unwrap(); // a state not yet sent
    let mut b = torque_bytes(7, answer, 50.0);
    b[30] ^= 1;
    fake.send_to(&b, addr).unwrap(); // corrupt
    let mut b = torque_bytes(7, answer, 50.0);
    b[4] = 9;
    let n = b.len() - 4;
    let c = checksum(&b[..n]);
    b[n..].copy_from_slice(&c.to_le_bytes());
    fake.send_to(&b, addr).unwrap(); // another version
    let mut nan = torque_bytes(7, answer, 0.0);
    nan[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
    let c = checksum(&nan[..n]);
    nan[n..].copy_from_slice(&c.to_le_bytes());
    fake.send_to(&nan, addr).unwrap(); // not a number
    UdpSocket::bind(local())
        .unwrap()
        .send_to(&torque_bytes(8, answer, 50.0), addr)
        .unwrap(); // a stranger
    fake.send_to(&torque_bytes(9, answer, 0.0), addr).unwrap(); // valid again
                                                                // then silence: the watchdog
    let began = Instant::now();
    let mut braked = None;
    while began.elapsed() < Duration::from_secs(5) {
        let s = latest_state(&fake);
        if s.brakes != 0 {
            braked = Some(s);
            break;
        }
    }
    assert!(braked.is_some(), "the brakes never engaged");
    // a command after the watchdog engaged: counted, not applied
    fake.send_to(&torque_bytes(10, braked.unwrap().sequence, 50.0), addr)
        .unwrap();
    thread::sleep(Duration::from_millis(20));
    stop.store(true, Ordering::Relaxed);
    let (r, plant) = server.join().unwrap();
    assert_eq!(r.torques_applied, 2, "{r:?}");
    assert_eq!(
        (
            r.hellos,
            r.duplicates,
            r.out_of_order,
            r.bad_answers,
            r.foreign,
            r.after_watchdog
        ),
        (1, 1, 1, 1, 1, 1),
        "{r:?}"
    );
    assert_eq!(
        (
            r.rejected.checksum,
            r.rejected.version,
            r.rejected.non_finite,
            r.rejected.total()
        ),
        (1, 1, 1, 3),
        "{r:?}"
    );
    assert_eq!(r.watchdog_trips, 1);
    assert!(
        r.brakes_engaged && plant.state().brake_engaged[..6].iter().all(|b| *b),
        "{r:?}"
    );
    let gap = r.watchdog_engaged_at.unwrap() - r.last_torque_at.unwrap();
    assert!(
        gap >= 0.020 - 1e-3,
        "engaged {gap} s after the last torque packet: a period before the watchdog time"
    );
    assert!(
        gap <= 0.020 + 0.1,
        "engaged {gap} s after the last torque packet"
    );
    eprintln!(
        "watchdog engaged {:.1} ms after the last torque packet",
        1e3 * gap
    );
}

/// The server's settings are checked.
#[test]
fn a_server_refuses_bad_settings() {
    let plant = || Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    let e = RobotServer::bind(
        plant(),
        local(),
        RobotConfig {
            drop: 1.5,
            ..RobotConfig::default()
        },
    )
    .err();
    assert!(matches!(e, Some(NetError::Config { what: "drop", .. })));
    let e = RobotServer::bind(
        plant(),
        local(),
        RobotConfig {
            delay: f64::NAN,
            ..RobotConfig::default()
        },
    )
    .err();
    assert!(
        matches!(e, Some(NetError::Config { what: "delay", .. })),
        "{e:?}"
    );
    let e = RobotServer::bind(
        plant(),
        local(),
        RobotConfig {
            delay: 0.1,
            delay_by: Duration::from_secs(2),
            ..RobotConfig::default()
        },
    )
    .err();
    assert!(
        matches!(
            e,
            Some(NetError::Config {
                what: "delay_by",
                ..
            })
        ),
        "{e:?}"
    );
    let e = RobotServer::bind(
        plant(),
        local(),
        RobotConfig {
            watchdog: Duration::ZERO,
            ..RobotConfig::default()
        },
    )
    .err();
    assert!(matches!(
        e,
        Some(NetError::Config {
            what: "watchdog",
            ..
        })
    ));
    // a watchdog no longer than the period would brake between any two packets
    let e = RobotServer::bind(
        plant(),
        local(),
        RobotConfig {
            watchdog: Duration::from_millis(1),
            ..RobotConfig::default()
        },
    )
    .err();
    assert!(
        matches!(
            e,
            Some(NetError::Config {
                what: "watchdog",
                ..
            })
        ),
        "{e:?}"
    );
    let e = NetworkRobot::connect(NetworkRobotConfig::new(0, local())).err();
    assert!(matches!(e, Some(NetError::Config { what: "dof", .. })));
    // nobody there: no state within the connect timeout
    let silent = UdpSocket::bind(local()).unwrap();
    let mut c = NetworkRobotConfig::new(6, silent.local_addr().unwrap());
    c.connect_timeout = Duration::from_millis(50);
    assert!(matches!(
        NetworkRobot::connect(c).err(),
        Some(NetError::NoState { .. })
    ));
}
