//! How a finished run is told: its log line and its `Up::Finished` frame,
//! for each kind of end (certain, hopeful, give-up).
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use gwn_firmware::protocol::{
    decode, encode, end_fields, end_of, Frame, Up, END_CERTAIN, END_GIVE_UP, END_HOPEFUL, MAX_FRAME,
};
use gwn_firmware::text;
use gwn_runtime::{End, Outcome, Step};

fn line(o: Outcome) -> String {
    let mut out = String::new();
    text::step(&mut out, 3, o.steps, 2, &Step::Finished(o)).unwrap();
    out
}

#[test]
fn each_end_has_its_log_line() {
    assert_eq!(line(Outcome::certain(1, 4)), "run 3: goal 1 in 4 steps");
    let hopeful = Outcome {
        goal: 1,
        steps: 4,
        end: End::Hopeful { probability: 0.95 },
    };
    assert_eq!(line(hopeful), "run 3: hopes goal 1 (p 0.9500) in 4 steps");
    let gave_up = Outcome {
        goal: u16::MAX,
        steps: 2,
        end: End::GiveUp,
    };
    assert_eq!(line(gave_up), "run 3: gave up in 2 steps");
    // Rounded to ten-thousandths, the ends of [0, 1] included.
    for (p, text) in [
        (0.0, "0.0000"),
        (1.0, "1.0000"),
        (0.123_456, "0.1235"),
        (0.999_99, "1.0000"),
    ] {
        assert_eq!(text::Probability(p).to_string(), text, "{p}");
    }
}

#[test]
fn each_end_crosses_the_link() {
    for (end, code, ppm) in [
        (End::Certain, END_CERTAIN, 1_000_000),
        (End::Hopeful { probability: 0.25 }, END_HOPEFUL, 250_000),
        (End::GiveUp, END_GIVE_UP, 0),
    ] {
        assert_eq!(end_fields(end), (code, ppm));
        assert_eq!(end_of(code, ppm), Some(end));
        let frame = Frame {
            seq: 9,
            body: Up::Finished {
                run: 1,
                node: 7,
                goal: u16::MAX,
                steps: u32::MAX,
                grasp: Some(1.5),
                end: code,
                ppm,
            },
        };
        let mut out = [0u8; MAX_FRAME];
        let mut bytes = encode(&frame, &mut out).unwrap().to_vec();
        bytes.pop(); // the delimiter
        assert_eq!(decode::<Up>(&mut bytes).unwrap(), frame);
    }
    assert_eq!(end_of(3, 0), None);
}
