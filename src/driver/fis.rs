//! `animat fis`: fuzzy controllers from files, evaluated on a CSV of inputs or converted between
//! formats.

use std::path::Path;

use crate::fuzzy::FuzzySystem;
use crate::{Error, Result};

/// Evaluates the controller in `controller` (`.fis` or `.fll`) on every row of the CSV
/// `inputs`, whose header names the controller's inputs (in any order; other columns are
/// ignored). Returns the outputs as CSV text: a header of the outputs' names, then one line per
/// row, each value printed as the shortest text that reads back to the same number. The engine
/// is one for the whole file, so a variable that keeps its previous value keeps it across rows.
pub fn eval(controller: &Path, inputs: &Path) -> Result<String> {
    let sys = FuzzySystem::load(controller)?;
    let rows = crate::fuzzy::read_inputs_csv(inputs, &sys)?;
    let mut engine = sys.engine()?;
    let mut y = vec![0.0; sys.outputs.len()];
    let names: Vec<&str> = sys.outputs.iter().map(|o| o.var.name.as_str()).collect();
    let mut text = names.join(",");
    text.push('\n');
    for (i, r) in rows.iter().enumerate() {
        engine
            .eval(r, &mut y)
            .map_err(|e| Error::Other(format!("{}: row {}: {e}", inputs.display(), i + 1)))?;
        // `{:?}` is the shortest text that reads back to the same f64.
        let vals: Vec<String> = y.iter().map(|v| format!("{v:?}")).collect();
        text.push_str(&vals.join(","));
        text.push('\n');
    }
    Ok(text)
}

/// Converts the controller in `input` (`.fis` or `.fll`) to `output` (`.fis`, `.fll` or
/// `.fcl`, by extension). Returns what the written format did not carry (read back and compared
/// where the format can be read; FCL is written only).
pub fn convert(input: &Path, output: &Path) -> Result<Vec<String>> {
    let sys = FuzzySystem::load(input)?;
    sys.save(output)?;
    if output.extension().is_some_and(|e| e != "fcl") {
        let back = FuzzySystem::load(output)?;
        return Ok(sys.differences(&back));
    }
    Ok(Vec::new())
}
