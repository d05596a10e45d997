//! Signing keys and signed plans: `gwn keygen`, `gwn sign`, `gwn plan
//! --sign`, and the key files every command that checks a signature reads.
//!
//! Key files are one line of text: `gwn-ed25519-secret-key HEX` (the
//! 32-byte seed; written with mode 0600, never printed) and
//! `gwn-ed25519-public-key HEX` (KEY.pub). Signing is `ed25519-dalek`; the
//! runtime verifies with another implementation (`gwn_runtime::envelope`).

use crate::io::{outln, write, Failure, Input};
use ed25519_dalek::{Signer, SigningKey};
use gwn_runtime::envelope::{self, PublicKey};
use std::io::Write as _;
use std::path::{Path, PathBuf};

const SECRET: &str = "gwn-ed25519-secret-key";
const PUBLIC: &str = "gwn-ed25519-public-key";

#[derive(clap::Args)]
pub struct KeygenArgs {
    /// The secret key's file (created, never replaced; mode 0600); the
    /// public key goes to the same path with `.pub` added.
    #[arg(short, long)]
    output: PathBuf,
}

/// How to sign a plan (`gwn sign`, `gwn plan --sign`).
#[derive(clap::Args, Clone)]
pub struct SealArgs {
    /// The plan's sequence number: a controller refuses a plan whose number
    /// is below the one it runs (anti-rollback). Default: the seconds since
    /// 1970, which grow from one signing to the next.
    #[arg(long, value_name = "N")]
    pub sequence: Option<u32>,
    /// The board the plan is for (a controller refuses another board's):
    /// mps2-an386 (also `gwn emulate --host`), stm32f407.
    #[arg(long, value_name = "BOARD", default_value = "mps2-an386")]
    pub board: String,
}

#[derive(clap::Args)]
pub struct SignArgs {
    /// The plan to sign: a table as `gwn plan` writes it (bin or hex).
    plan: PathBuf,
    /// The secret key (from `gwn keygen`).
    #[arg(long, value_name = "KEY")]
    key: PathBuf,
    /// Where to write the signed plan (replaced atomically).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    seal: SealArgs,
}

pub fn keygen(a: KeygenArgs) -> Result<(), Failure> {
    let mut pub_path = a.output.clone().into_os_string();
    pub_path.push(".pub");
    let pub_path = PathBuf::from(pub_path);
    let mut seed = [0u8; 32];
    rand::TryRngCore::try_fill_bytes(&mut rand::rngs::OsRng, &mut seed)
        .map_err(|e| Failure::input(format!("no randomness from the system: {e}")))?;
    let key = SigningKey::from_bytes(&seed);
    let public = key.verifying_key().to_bytes();
    let secret_line = format!("{SECRET} {}\n", hex::encode(seed));
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode_0600()
        .open(&a.output)
        .map_err(|e| {
            Failure::input(format!(
                "{}: cannot create the key file (an existing key is never replaced): {e}",
                a.output.display()
            ))
        })?;
    f.write_all(secret_line.as_bytes())
        .and_then(|()| f.sync_all())
        .map_err(|e| Failure::input(format!("{}: {e}", a.output.display())))?;
    write(
        &pub_path,
        format!("{PUBLIC} {}\n", hex::encode(public)).as_bytes(),
        &[],
    )?;
    outln!(
        "key {} written: secret in {}, public in {}",
        hex::encode(envelope::key_id(&public)),
        a.output.display(),
        pub_path.display()
    )?;
    Ok(())
}

trait Mode0600 {
    fn mode_0600(&mut self) -> &mut Self;
}

impl Mode0600 for std::fs::OpenOptions {
    fn mode_0600(&mut self) -> &mut Self {
        std::os::unix::fs::OpenOptionsExt::mode(self, 0o600)
    }
}

/// The 32 bytes on a key file's one line, after `label`.
fn read_key(path: &Path, label: &str, input: Input) -> Result<[u8; 32], Failure> {
    let bytes = input.read(path)?;
    let text = String::from_utf8_lossy(&bytes);
    let line = text.lines().next().unwrap_or("");
    let bad = |why: String| Failure::input(format!("{}:1: {why}", path.display())).in_file(path);
    let Some(hex_part) = line.strip_prefix(label).map(str::trim) else {
        let other = if label == SECRET { PUBLIC } else { SECRET };
        let why = if line.starts_with(other) {
            format!("a {other}, not a {label}")
        } else {
            format!("expected `{label} HEX`")
        };
        return Err(bad(why));
    };
    let mut key = [0u8; 32];
    hex::decode_to_slice(hex_part, &mut key)
        .map_err(|e| bad(format!("`{hex_part}`: not 64 hexadecimal digits ({e})")))?;
    Ok(key)
}

pub fn read_secret(path: &Path, input: Input) -> Result<SigningKey, Failure> {
    read_key(path, SECRET, input).map(|seed| SigningKey::from_bytes(&seed))
}

pub fn read_public_key(path: &Path, input: Input) -> Result<PublicKey, Failure> {
    read_key(path, PUBLIC, input)
}

pub fn read_public(paths: &[PathBuf], input: Input) -> Result<Vec<PublicKey>, Failure> {
    let max = gwn_firmware::keyring::MAX_KEYS;
    if paths.len() > max {
        return Err(Failure::input(format!(
            "{} keys given: a controller holds at most {max}",
            paths.len()
        )));
    }
    paths.iter().map(|p| read_public_key(p, input)).collect()
}

/// The key region (`gwn_firmware::keyring`) holding `keys`.
pub fn region(keys: &[PublicKey]) -> Result<Vec<u8>, Failure> {
    let mut out = vec![0u8; 12 + 32 * keys.len()];
    let n = gwn_firmware::keyring::encode(keys, &mut out)
        .ok_or_else(|| Failure::input(format!("{} keys: give 1 to 4", keys.len())))?;
    out.truncate(n);
    Ok(out)
}

/// `table` in an envelope signed by `key`.
pub fn seal(table: &[u8], key: &SigningKey, a: &SealArgs) -> Result<Vec<u8>, Failure> {
    let boards: Vec<&str> = gwn_firmware::board::PLAN_REGIONS
        .iter()
        .map(|r| r.board)
        .collect();
    if !boards.contains(&a.board.as_str()) {
        return Err(Failure::input(format!(
            "--board {}: expected one of {}",
            a.board,
            boards.join(", ")
        )));
    }
    let sequence = match a.sequence {
        Some(n) => n,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .ok()
            .and_then(|d| u32::try_from(d.as_secs()).ok())
            .ok_or_else(|| {
                Failure::input("the clock is outside 1970-2106: give --sequence".into())
            })?,
    };
    let public = key.verifying_key().to_bytes();
    let header = envelope::header(&public, sequence, &a.board, table.len())
        .ok_or_else(|| Failure::input("the table is too large to sign".into()))?;
    let mut out = header.to_vec();
    out.extend_from_slice(table);
    let signature = key.sign(&out);
    out.extend_from_slice(&signature.to_bytes());
    Ok(out)
}

pub fn sign(a: SignArgs, input: Input) -> Result<(), Failure> {
    let table = crate::image::read_plan(input, &a.plan)?;
    if table.seal.is_some() {
        return Err(Failure::input(format!(
            "{}: already signed (sign the table inside, from gwn plan)",
            a.plan.display()
        ))
        .in_file(&a.plan));
    }
    crate::io::parse(&a.plan, &table.bytes)?;
    let key = read_secret(&a.key, input)?;
    let signed = seal(&table.bytes, &key, &a.seal)?;
    write(&a.output, &signed, &[&a.plan, &a.key])?;
    let env = envelope::Envelope::parse(&signed)
        .map_err(|c| Failure::input(format!("the envelope written does not decode: {c}")))?;
    outln!(
        "{}: plan signed by key {}, sequence {}, for {} ({} bytes)",
        a.output.display(),
        hex::encode(env.seal.key_id),
        env.seal.sequence,
        env.seal.board(),
        signed.len()
    )?;
    Ok(())
}
