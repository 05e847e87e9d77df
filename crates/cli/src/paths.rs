//! Path checks the subcommands share.

use std::path::Path;

use anyhow::bail;

/// True when `a` and `b` name the same existing file (after resolving links and `..`); false
/// when either does not exist.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Refuses to write `output` when it is one of `inputs` (by [`same_file`]), before anything is
/// read or written: `OUTPUT: refusing to overwrite the input; choose another WHAT` (`an input`
/// when there are several). `what` names the option to change, e.g. `--out`.
pub(crate) fn refuse_input_as_output(
    output: &Path,
    inputs: &[&Path],
    what: &str,
) -> anyhow::Result<()> {
    if inputs.iter().any(|input| same_file(input, output)) {
        let input = if inputs.len() == 1 {
            "the input"
        } else {
            "an input"
        };
        bail!(
            "{}: refusing to overwrite {input}; choose another {what}",
            output.display()
        );
    }
    Ok(())
}
