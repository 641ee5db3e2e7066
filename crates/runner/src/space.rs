//! Whether a run's logs fit where they go, decided before anything is written: each log's
//! bound ([`logbook::LogSize`]: its exact header and the longest a tick can be, uncompressed)
//! over the run's ticks, against the space the output folder's file system has left.

use std::path::{Path, PathBuf};

use scenario::Variant;

use crate::Error;
use crate::summary::{LogFigures, log_info};

/// The logs of a run: where they go and each one's bound.
#[derive(Debug, Clone)]
pub struct LogPlan {
    pub dir: PathBuf,
    pub logs: Vec<LogFigures>,
}

impl LogPlan {
    /// The bounds of the logs of `runs` in `dir` (`<dir>/<variant>.mcap`), each over its
    /// variant's ticks. Writes nothing.
    pub fn new(scenario: &str, runs: &[Variant], dir: &Path) -> Result<Self, Error> {
        let logs = runs
            .iter()
            .map(|v| {
                Ok(LogFigures {
                    variant: v.name().to_string(),
                    file: logbook::VariantLog::file_name(v.name()),
                    bytes_bound: bound(scenario, v)?,
                    bytes: None,
                })
            })
            .collect::<Result<_, Error>>()?;
        Ok(Self {
            dir: dir.to_path_buf(),
            logs,
        })
    }

    /// The sum of the bounds, bytes (saturating: a bound of a run beyond any disk is
    /// `u64::MAX`).
    pub fn bound(&self) -> u64 {
        (self.logs.iter()).fold(0u64, |sum, l| sum.saturating_add(l.bytes_bound))
    }

    /// Refuses the run (exit 2, both figures) when its logs could take more than the file
    /// system of its folder has free ([`refuse_unless_it_fits`]).
    pub fn refuse_unless_it_fits(&self) -> Result<(), Error> {
        let files: Vec<PathBuf> = self.logs.iter().map(|l| self.dir.join(&l.file)).collect();
        refuse_unless_it_fits(&self.dir, self.bound(), &files)
    }

    /// Records each log's size once written (`None` where there is no file).
    pub fn measure(&mut self) {
        for l in &mut self.logs {
            l.bytes = std::fs::metadata(self.dir.join(&l.file))
                .ok()
                .map(|m| m.len());
        }
    }
}

/// The most the log of `variant` (of the scenario `scenario`) can take, bytes.
pub fn bound(scenario: &str, variant: &Variant) -> Result<u64, Error> {
    Ok(logbook::log_size(&log_info(scenario, variant))?.bound(ticks(variant)))
}

/// Refuses (exit 2, both figures) logs that could take `needed` bytes in `dir` when its file
/// system has less free, counting the space of the `replaced` files they will overwrite.
pub fn refuse_unless_it_fits(dir: &Path, needed: u64, replaced: &[PathBuf]) -> Result<(), Error> {
    let existing = dir.ancestors().find(|d| d.exists()).unwrap_or(dir);
    let free =
        fs4::available_space(existing).map_err(Error::file(existing, crate::FileAction::Read))?;
    let replaced: u64 = (replaced.iter())
        .filter_map(|f| std::fs::metadata(f).ok())
        .map(|m| m.len())
        .sum();
    let available = free.saturating_add(replaced);
    if needed > available {
        return Err(Error::NoSpace {
            dir: dir.to_path_buf(),
            needed,
            available,
        });
    }
    Ok(())
}

/// The control ticks a variant logs: one per control period (a 4 s run logs 2 000).
pub fn ticks(v: &Variant) -> u64 {
    (v.spec.duration / ports::CONTROL_PERIOD).round() as u64
}

/// Bytes as a person reads them: `2.61 MB`, `35.2 TB` (powers of 1000).
pub fn human(bytes: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = bytes as f64;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{x:.3} {}", units[u])
    }
}
