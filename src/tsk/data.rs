//! Identification data: a CSV with a header, columns chosen as inputs and outputs.

use std::path::Path;

use crate::{Error, Result};

/// Input-output pairs, row-major: sample `k` has inputs `x[k * inputs.len()..]` and outputs
/// `y[k * outputs.len()..]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// The input columns' names.
    pub inputs: Vec<String>,
    /// The output columns' names.
    pub outputs: Vec<String>,
    /// Inputs, one row per sample.
    pub x: Vec<f64>,
    /// Outputs, one row per sample.
    pub y: Vec<f64>,
}

impl Dataset {
    /// Builds a data set from rows (each `inputs.len()` and `outputs.len()` long); refuses
    /// ragged rows and values that are not finite or beyond
    /// [`limits::TSK_VALUE`](crate::limits::TSK_VALUE) in magnitude.
    pub fn new(
        inputs: Vec<String>,
        outputs: Vec<String>,
        x: Vec<f64>,
        y: Vec<f64>,
    ) -> Result<Self> {
        let (d, m) = (inputs.len(), outputs.len());
        if d == 0 || m == 0 {
            return Err(Error::Other(
                "a data set needs at least one input and one output".into(),
            ));
        }
        if !x.len().is_multiple_of(d) || !y.len().is_multiple_of(m) || x.len() / d != y.len() / m {
            return Err(Error::Other(format!(
                "{} input values for {d} inputs and {} output values for {m} outputs do not make whole samples",
                x.len(),
                y.len()
            )));
        }
        if let Some(k) = x.iter().chain(&y).position(|&v| !in_bounds(v)) {
            return Err(Error::Other(format!(
                "value {k} of the data set is not a finite number of magnitude at most {:e}",
                crate::limits::TSK_VALUE
            )));
        }
        Ok(Self {
            inputs,
            outputs,
            x,
            y,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.x.len() / self.inputs.len().max(1)
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The inputs of sample `k`.
    pub fn xs(&self, k: usize) -> &[f64] {
        let d = self.inputs.len();
        &self.x[k * d..(k + 1) * d]
    }

    /// The outputs of sample `k`.
    pub fn ys(&self, k: usize) -> &[f64] {
        let m = self.outputs.len();
        &self.y[k * m..(k + 1) * m]
    }

    /// Output column `o` over all samples.
    pub fn column(&self, o: usize) -> Vec<f64> {
        let m = self.outputs.len();
        self.y.iter().skip(o).step_by(m).copied().collect()
    }

    /// Reads `inputs` and `outputs` (column names, or 1-based column numbers) from the CSV at
    /// `path`: the outputs of row `t + lag` are paired with the inputs of row `t` (`lag = 1`
    /// identifies one step ahead). Errors name the file, the row (1 = the header) and the column:
    /// a missing value, a cell that is not a finite number or is beyond
    /// [`limits::TSK_VALUE`](crate::limits::TSK_VALUE) in magnitude, an unknown column, a column
    /// whose header name is not a variable name (letters, digits, `_`, `-`, `.`) or repeats
    /// another chosen column's, fewer samples than inputs + 1.
    pub fn load(path: &Path, inputs: &[String], outputs: &[String], lag: usize) -> Result<Self> {
        let name = path.display().to_string();
        let bad = |row: u64, msg: String| Error::Other(format!("{name}: row {row}: {msg}"));
        let text = crate::config::read(path)?;
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| bad(1, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        let find = |c: &str, role: &str| -> Result<usize> {
            let hits: Vec<usize> = (0..header.len()).filter(|&i| header[i] == c).collect();
            match hits.as_slice() {
                [i] => Ok(*i),
                [] => match c.parse::<usize>() {
                    Ok(k) if (1..=header.len()).contains(&k) => Ok(k - 1),
                    _ => Err(bad(
                        1,
                        format!(
                            "{role} column `{c}` is not in the header ({})",
                            header.join(",")
                        ),
                    )),
                },
                _ => Err(bad(1, format!("column `{c}` appears more than once"))),
            }
        };
        if inputs.is_empty() || outputs.is_empty() {
            return Err(Error::Other(format!(
                "{name}: at least one input and one output column are needed"
            )));
        }
        let ci = inputs
            .iter()
            .map(|c| find(c, "input"))
            .collect::<Result<Vec<_>>>()?;
        let co = outputs
            .iter()
            .map(|c| find(c, "output"))
            .collect::<Result<Vec<_>>>()?;
        // A column named twice, perhaps once by name and once by number.
        let all: Vec<usize> = ci.iter().chain(&co).copied().collect();
        let given: Vec<&String> = inputs.iter().chain(outputs).collect();
        let role = |i: usize| if i < ci.len() { "input" } else { "output" };
        for k in 0..all.len() {
            if let Some(j) = all[..k].iter().position(|&d| d == all[k]) {
                return Err(bad(
                    1,
                    format!(
                        "column `{}` is given twice: {} `{}` and {} `{}`",
                        header[all[k]],
                        role(j),
                        given[j],
                        role(k),
                        given[k]
                    ),
                ));
            }
        }
        // The model's variables take the header's names: each a name every controller format
        // carries, no two alike (a header may repeat a name that the columns' numbers choose).
        for (k, &c) in all.iter().enumerate() {
            let named = &header[c];
            if !crate::fuzzy::valid_name(named) {
                return Err(bad(
                    1,
                    format!(
                        "{} column {} (`{}`) is named `{named}`: the model's variables take the \
                         header's names, of letters, digits, `_`, `-` and `.`",
                        role(k),
                        c + 1,
                        given[k]
                    ),
                ));
            }
            if let Some(j) = all[..k].iter().position(|&d| header[d] == *named) {
                return Err(bad(
                    1,
                    format!(
                        "columns {} ({} `{}`) and {} ({} `{}`) are both named `{named}`: the \
                         model's variables take the header's names, one each",
                        all[j] + 1,
                        role(j),
                        given[j],
                        c + 1,
                        role(k),
                        given[k]
                    ),
                ));
            }
        }
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let wanted: Vec<usize> = ci.iter().chain(&co).copied().collect();
        for (k, rec) in rdr.records().enumerate() {
            let row = k as u64 + 2;
            let rec = rec.map_err(|e| bad(row, e.to_string()))?;
            if let Some(extra) = (header.len()..rec.len()).find(|&i| !rec[i].is_empty()) {
                return Err(bad(
                    row,
                    format!(
                        "column {}: `{}` is beyond the header's {} columns",
                        extra + 1,
                        &rec[extra],
                        header.len()
                    ),
                ));
            }
            let mut vals = vec![f64::NAN; header.len()];
            for &c in &wanted {
                let text = rec.get(c).unwrap_or("");
                if text.is_empty() {
                    return Err(bad(row, format!("column `{}`: missing value", header[c])));
                }
                match crate::fuzzy::parse_num(text) {
                    Some(v) if in_bounds(v) => vals[c] = v,
                    Some(v) if v.is_finite() => {
                        return Err(bad(
                            row,
                            format!(
                                "column `{}`: `{text}` is beyond the largest magnitude {:e}",
                                header[c],
                                crate::limits::TSK_VALUE
                            ),
                        ));
                    }
                    _ => {
                        return Err(bad(
                            row,
                            format!("column `{}`: `{text}` is not a finite number", header[c]),
                        ));
                    }
                }
            }
            rows.push(vals);
        }
        let pairs = rows.len().saturating_sub(lag);
        if pairs < inputs.len() + 1 {
            return Err(bad(
                rows.len() as u64 + 1,
                format!(
                    "{} data rows give {pairs} samples (lag {lag}), fewer than the {} inputs + 1",
                    rows.len(),
                    inputs.len()
                ),
            ));
        }
        let mut x = Vec::with_capacity(pairs * ci.len());
        let mut y = Vec::with_capacity(pairs * co.len());
        for t in 0..pairs {
            x.extend(ci.iter().map(|&c| rows[t][c]));
            y.extend(co.iter().map(|&c| rows[t + lag][c]));
        }
        let names = |cs: &[usize]| cs.iter().map(|&c| header[c].clone()).collect();
        Self::new(names(&ci), names(&co), x, y)
    }
}

/// Whether `v` is a value the least squares take: finite and of magnitude at most
/// [`limits::TSK_VALUE`](crate::limits::TSK_VALUE).
fn in_bounds(v: f64) -> bool {
    v.abs() <= crate::limits::TSK_VALUE
}

/// The first column given twice as written in `inputs` and `outputs`: `("inputs", c)` for an input
/// given twice, `("outputs", c)` for an output given twice or an output that is also an input.
/// ([`Dataset::load`] also refuses a column given once by name and once by number.)
pub fn repeated_column(inputs: &[String], outputs: &[String]) -> Option<(&'static str, String)> {
    let all: Vec<&String> = inputs.iter().chain(outputs).collect();
    (0..all.len()).find_map(|k| {
        all[..k].contains(&all[k]).then(|| {
            let which = if k < inputs.len() {
                "inputs"
            } else {
                "outputs"
            };
            (which, all[k].clone())
        })
    })
}

/// Splits a comma-separated column list (`x1,x2` or `1,2`).
pub fn columns(list: &str) -> Vec<String> {
    list.split(',')
        .map(|c| c.trim().to_string())
        .filter(|c| !c.is_empty())
        .collect()
}
