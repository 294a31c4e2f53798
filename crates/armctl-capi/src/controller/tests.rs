use super::*;

#[test]
fn the_c_names_are_the_rust_names() {
    // catches: a cause or kind added in the core without its C string, or the order drifting
    for (k, name) in FaultReason::NAMES.iter().enumerate() {
        assert_eq!(CAUSES[k].to_str().unwrap(), *name);
    }
    let kinds = [
        EventKind::Accepted {
            move_id: 0,
            time_to_go: 0.0,
        },
        EventKind::Started {
            move_id: 0,
            time_to_go: 0.0,
            min_durations: [0.0; 12],
        },
        EventKind::Hover { duration: 0.0 },
        EventKind::Stopping { move_id: 0 },
        EventKind::Aborted {
            move_id: 0,
            joint: 0,
            path_error: 0.0,
        },
        EventKind::Cleared,
        EventKind::Fault {
            reason: FaultReason::MissedTicks {
                gap: 0.0,
                bound: 0.0,
            },
        },
        EventKind::Arrival {
            move_id: 0,
            joint: 0,
            position_error: 0.0,
            velocity: 0.0,
        },
        EventKind::PayloadEstimate {
            move_id: 0,
            mass: 0.0,
            com: [0.0; 3],
            mass_std: 0.0,
        },
    ];
    for k in kinds {
        let (kind, ..) = event_fields(&k);
        assert_eq!(KIND_NAMES[kind as usize].to_str().unwrap(), k.name());
    }
}
