//! Reads a region or a symbol of a board's `memory.x` (shared by build.rs, which makes
//! `board::PLAN_REGIONS` from the boards' scripts, and its test).

/// `ORIGIN` and `LENGTH` of region `name` in a linker script: hexadecimal
/// or decimal numbers, lengths also in `K` or `M`.
pub fn region(script: &str, name: &str) -> Option<(u32, u32)> {
    let line = script.lines().find(|l| {
        l.trim_start()
            .strip_prefix(name)
            .is_some_and(|rest| rest.trim_start().starts_with(':'))
    })?;
    let field = |key: &str| -> Option<u32> {
        let v = line.split(key).nth(1)?.trim_start_matches([' ', '=']);
        number(v.split([',', ' ']).next()?)
    };
    Some((field("ORIGIN")?, field("LENGTH")?))
}

/// The value of symbol `name` assigned in a linker script (`name = 4K;`).
pub fn symbol(script: &str, name: &str) -> Option<u32> {
    let line = script.lines().find_map(|l| {
        l.trim_start()
            .strip_prefix(name)
            .and_then(|rest| rest.trim_start().strip_prefix('='))
    })?;
    number(line.trim().trim_end_matches(';').trim())
}

fn number(v: &str) -> Option<u32> {
    if let Some(k) = v.strip_suffix('K') {
        return number(k)?.checked_mul(1024);
    }
    if let Some(m) = v.strip_suffix('M') {
        return number(m)?.checked_mul(1024 * 1024);
    }
    match v.strip_prefix("0x") {
        Some(hex) => u32::from_str_radix(&hex.replace('_', ""), 16).ok(),
        None => v.parse().ok(),
    }
}
