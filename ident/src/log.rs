//! Logged data as CSV.
//!
//! The first line that is neither empty nor a `#` comment is the header; columns are separated
//! by commas and named
//!
//! | column | meaning | required |
//! |---|---|---|
//! | `t` | time (s), strictly increasing | yes |
//! | `q0` … `q{N-1}` | joint positions, in the model's joint order | yes |
//! | `qd0` … | joint velocities | no (differentiated from q when absent) |
//! | `qdd0` … | joint accelerations | no (differentiated from q̇ when absent) |
//! | `tau0` … | joint torques (N·m or N) | for estimate and validate |
//!
//! in any order. Other columns are ignored (and listed in [`Log::ignored`]). Every value must be
//! a finite number. Errors name the file, the line and the column.

use crate::IdentError;
use std::path::Path;

/// Largest log file read (bytes).
pub const MAX_LOG_BYTES: u64 = 1 << 30;

/// A log as read: every row's values, each optional group all present or all absent.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// The file, as messages name it.
    pub file: String,
    /// The line (1-based) of each row.
    pub lines: Vec<usize>,
    /// Times.
    pub t: Vec<f64>,
    /// Positions, one row per sample.
    pub q: Vec<Vec<f64>>,
    /// Velocities, when logged.
    pub qd: Option<Vec<Vec<f64>>>,
    /// Accelerations, when logged.
    pub qdd: Option<Vec<Vec<f64>>>,
    /// Torques, when logged.
    pub tau: Option<Vec<Vec<f64>>>,
    /// Header columns that are none of the above.
    pub ignored: Vec<String>,
}

impl Log {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Reads the log at `path` for a model of `dof` joints; `need_tau` makes the torque columns
/// required.
pub fn read_log(path: &Path, dof: usize, need_tau: bool) -> Result<Log, IdentError> {
    let shown = path.display().to_string();
    let text = dynreg_codegen::read::read_to_string_capped(path, MAX_LOG_BYTES, "log file")
        .map_err(|e| IdentError::new(format!("{shown}: {e}")))?;
    parse_log(&text, &shown, dof, need_tau)
}

/// Which quantity a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Group {
    Q,
    Qd,
    Qdd,
    Tau,
}

const GROUPS: [(Group, &str); 4] = [
    (Group::Q, "q"),
    (Group::Qd, "qd"),
    (Group::Qdd, "qdd"),
    (Group::Tau, "tau"),
];

/// `q3` → (Q, 3); longest prefix first so `qdd1` is not `qd` + `d1`.
fn classify(name: &str) -> Option<(Group, usize)> {
    for (group, prefix) in [GROUPS[2], GROUPS[1], GROUPS[3], GROUPS[0]] {
        if let Some(rest) = name.strip_prefix(prefix)
            && !rest.is_empty()
            && rest.bytes().all(|b| b.is_ascii_digit())
            && (rest == "0" || !rest.starts_with('0'))
        {
            return rest.parse().ok().map(|i| (group, i));
        }
    }
    None
}

/// Parses log text (`file` names it in messages).
pub fn parse_log(text: &str, file: &str, dof: usize, need_tau: bool) -> Result<Log, IdentError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (header_line, header) = lines.next().ok_or_else(|| {
        IdentError::new(format!(
            "{file}: no header line: expected columns `t,q0,…,q{},tau0,…`",
            dof.saturating_sub(1)
        ))
    })?;
    let at = |line: usize, msg: String| IdentError::new(format!("{file}:{line}: {msg}"));
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut time_col = None;
    // columns[group][joint] = header column index
    let mut columns: Vec<Vec<Option<usize>>> = vec![vec![None; dof]; 4];
    let mut extra_indices: Vec<(Group, usize, usize)> = Vec::new();
    let mut ignored = Vec::new();
    for (c, name) in names.iter().enumerate() {
        if let Some(first) = names[..c].iter().position(|n| n == name) {
            return Err(at(
                header_line,
                format!(
                    "column `{name}` appears twice (columns {} and {})",
                    first + 1,
                    c + 1
                ),
            ));
        }
        if name == "t" {
            time_col = Some(c);
        } else if let Some((group, joint)) = classify(name) {
            let g = GROUPS.iter().position(|(x, _)| *x == group).unwrap_or(0);
            if joint < dof {
                columns[g][joint] = Some(c);
            } else {
                extra_indices.push((group, joint, c));
            }
        } else {
            ignored.push(name.clone());
        }
    }
    let time_col = time_col.ok_or_else(|| {
        at(
            header_line,
            "missing column `t` (time in seconds)".to_string(),
        )
    })?;
    // A column beyond the robot's joints: the log is of another robot.
    if let Some(&(group, joint, _)) = extra_indices.iter().min_by_key(|(_, _, c)| *c) {
        let prefix = GROUPS
            .iter()
            .find(|(g, _)| *g == group)
            .map_or("q", |x| x.1);
        let most = extra_indices
            .iter()
            .map(|(_, j, _)| j + 1)
            .max()
            .unwrap_or(joint + 1);
        return Err(at(
            header_line,
            format!(
                "column `{prefix}{joint}`: the log has at least {most} joints, the robot has \
                 {dof} (columns {prefix}0…{prefix}{})",
                dof.saturating_sub(1)
            ),
        ));
    }
    let mut present = [false; 4];
    for (g, (_, prefix)) in GROUPS.iter().enumerate() {
        let found = columns[g].iter().filter(|c| c.is_some()).count();
        let required = g == 0 || (g == 3 && need_tau);
        if found == 0 && !required {
            continue;
        }
        if let Some(j) = columns[g].iter().position(Option::is_none) {
            let what = if found == 0 {
                format!("missing column `{prefix}{j}`")
            } else {
                format!(
                    "missing column `{prefix}{j}`: the log has {found} of the robot's {dof} \
                     `{prefix}` columns"
                )
            };
            return Err(at(header_line, what));
        }
        present[g] = true;
    }
    let mut log = Log {
        file: file.to_string(),
        ignored,
        qd: present[1].then(Vec::new),
        qdd: present[2].then(Vec::new),
        tau: present[3].then(Vec::new),
        ..Log::default()
    };
    let mut previous: Option<(f64, usize)> = None;
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(at(
                line,
                format!(
                    "{} fields, the header (line {header_line}) has {} columns",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        let value = |c: usize| -> Result<f64, IdentError> {
            let raw = fields[c];
            let v: f64 = raw.parse().map_err(|_| {
                at(
                    line,
                    format!(
                        "column `{}` (column {}): `{raw}` is not a number",
                        names[c],
                        c + 1
                    ),
                )
            })?;
            if !v.is_finite() {
                return Err(at(
                    line,
                    format!(
                        "column `{}` (column {}): {raw} is not a finite number",
                        names[c],
                        c + 1
                    ),
                ));
            }
            Ok(v)
        };
        let t = value(time_col)?;
        if let Some((before, before_line)) = previous
            && t <= before
        {
            return Err(at(
                line,
                format!("column `t`: time {t} does not increase (line {before_line} has {before})"),
            ));
        }
        previous = Some((t, line));
        log.t.push(t);
        log.lines.push(line);
        let row = |g: usize| -> Result<Vec<f64>, IdentError> {
            columns[g]
                .iter()
                .map(|c| value(c.unwrap_or(time_col)))
                .collect()
        };
        log.q.push(row(0)?);
        if let Some(v) = log.qd.as_mut() {
            v.push(row(1)?);
        }
        if let Some(v) = log.qdd.as_mut() {
            v.push(row(2)?);
        }
        if let Some(v) = log.tau.as_mut() {
            v.push(row(3)?);
        }
    }
    if log.is_empty() {
        return Err(IdentError::new(format!(
            "{file}: no samples after the header (line {header_line})"
        )));
    }
    Ok(log)
}

/// Fails unless `samples` samples of `dof` joints over-determine `params` parameters, naming the
/// file.
pub fn check_enough(
    file: &str,
    samples: usize,
    dof: usize,
    params: usize,
) -> Result<(), IdentError> {
    if samples * dof <= params {
        return Err(IdentError::new(format!(
            "{file}: too few samples: {samples} samples × {dof} joints = {} equations for {params} \
             parameters (need more than {params})",
            samples * dof
        )));
    }
    Ok(())
}

/// Writes samples as CSV with the header this module reads (q̇, q̈ always; τ when present).
pub fn to_csv(samples: &crate::Samples) -> String {
    use std::fmt::Write as _;
    let n = samples.q.first().map_or(0, Vec::len);
    let mut out = String::from("t");
    for prefix in ["q", "qd", "qdd"] {
        for j in 0..n {
            let _ = write!(out, ",{prefix}{j}");
        }
    }
    if samples.tau.is_some() {
        for j in 0..n {
            let _ = write!(out, ",tau{j}");
        }
    }
    out.push('\n');
    for k in 0..samples.len() {
        let _ = write!(out, "{}", samples.t[k]);
        for v in samples.q[k]
            .iter()
            .chain(&samples.qd[k])
            .chain(&samples.qdd[k])
            .chain(samples.tau.as_ref().map_or(&[][..], |t| &t[k][..]))
        {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}
