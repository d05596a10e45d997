//! `gwn explain`: a table as text.

use crate::io::{parse, Failure, Input};
use gwn_domains::render::{self, Labels};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    #[arg(long)]
    task: Option<PathBuf>,
    /// With --task: at every node, the probability that a run reaches it
    /// and the entropy of the state there (bits), and the bits its move
    /// gains (a sensing: the mutual information of reading and state; an
    /// action: the entropy before minus after), under the task's
    /// probabilities.
    #[arg(long, requires = "task")]
    info: bool,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let table = crate::image::read_plan(input, &a.plan)?;
    let bytes = table.bytes;
    let p = parse(&a.plan, &bytes)?;
    let (labels, task) = match &a.task {
        Some(t) => {
            let task = input.task_verified(&a.plan, &p, t)?;
            (task.labels(&p), Some(task))
        }
        None => (Labels::of_plan(&p), None),
    };
    let mut text = String::new();
    if let Some(seal) = &table.seal {
        text.push_str(&seal_line(seal));
        text.push('\n');
    }
    text.push_str(&render::explain(&p, &labels));
    if let (true, Some(t)) = (a.info, &task) {
        let Some(nodes) = t.node_info(&p) else {
            return Err(Failure::input(format!(
                "{}: --info needs the task's probabilities, which this {} task does not model",
                a.task.as_deref().unwrap_or(&a.plan).display(),
                t.domain()
            )));
        };
        text.push_str("information (probability of reaching the node, entropy of the state there, bits its move gains):\n");
        for (i, n) in nodes.iter().enumerate() {
            let gain = n
                .gained_bits
                .map_or(String::new(), |g| format!(", gains {g:.4} bits"));
            text.push_str(&format!(
                "n{i}  p {:.4}, entropy {:.4} bits{gain}\n",
                n.probability, n.entropy_bits
            ));
        }
    }
    crate::io::stdout(text.as_bytes())?;
    Ok(())
}

/// A signed plan's envelope, as `explain` and `verify` print it (the
/// signature is checked only where a key is given: `gwn verify --key`).
pub fn seal_line(seal: &gwn_runtime::envelope::Seal) -> String {
    format!(
        "signed: key {}, sequence {}, board {}",
        hex::encode(seal.key_id),
        seal.sequence,
        seal.board()
    )
}
