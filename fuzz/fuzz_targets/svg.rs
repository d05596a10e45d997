//! The SVG reader: the input is the file a `[part]` names with
//! `svg = "part.svg"`, read and validated as the part (`part::load`).
#![no_main]

use gwn_domains::part::{self, PartSection};
use gwn_domains::source::Source;
use libfuzzer_sys::fuzz_target;
use toml::Spanned;

const TASK: &str = "[part]\nsvg = \"part.svg\"\n";

#[derive(serde::Deserialize)]
struct File {
    part: Spanned<PartSection>,
}

fuzz_target!(|data: &[u8]| {
    // Text that is not UTF-8 fails in the read, before the reader.
    if std::str::from_utf8(data).is_err() {
        return;
    }
    let dir = gwn_fuzz::scratch();
    std::fs::write(dir.join("part.svg"), data).expect("part.svg");
    let file = gwn_fuzz::task_path();
    let src = Source {
        file: &file,
        text: TASK,
        limit: gwn_domains::source::DEFAULT_INPUT_LIMIT,
        deadline: None,
    };
    let parsed: File = toml::from_str(TASK).expect("the [part] section");
    let _ = part::load(&src, &parsed.part, dir);
});
