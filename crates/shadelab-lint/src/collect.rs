//! The findings of a lint run, per check: complete counts and a list capped at `max_listed`.

use crate::{Check, CheckCount, Finding, LintReport, Severity};

/// Findings per check: complete counts, a capped list.
pub(crate) struct Collector {
    max: usize,
    counts: Vec<usize>,
    lists: Vec<Vec<Finding>>,
}

impl Collector {
    pub(crate) fn new(max: usize) -> Self {
        Self {
            max,
            counts: vec![0; Check::ALL.len()],
            lists: vec![Vec::new(); Check::ALL.len()],
        }
    }

    fn slot(check: Check) -> usize {
        Check::ALL
            .iter()
            .position(|&c| c == check)
            .expect("every check is in ALL")
    }

    /// Findings of `check` counted so far.
    pub(crate) fn count(&self, check: Check) -> usize {
        self.counts[Self::slot(check)]
    }

    /// Count one finding; `make` builds it only while the list has room.
    pub(crate) fn add(&mut self, check: Check, make: impl FnOnce() -> Finding) {
        let k = Self::slot(check);
        self.counts[k] += 1;
        if self.lists[k].len() < self.max {
            self.lists[k].push(make());
        }
    }

    pub(crate) fn push(&mut self, f: Finding) {
        let check = f.check;
        self.add(check, || f);
    }

    /// Count `n` findings of `check` without listing them (they were listed by [`Self::list`]).
    pub(crate) fn count_only(&mut self, check: Check, n: usize) {
        self.counts[Self::slot(check)] += n;
    }

    /// List `f` without counting it.
    pub(crate) fn list(&mut self, f: Finding) {
        let k = Self::slot(f.check);
        if self.lists[k].len() < self.max {
            self.lists[k].push(f);
        }
    }

    /// Add what `other` (a collector of later checks) holds, as if its findings had been made
    /// here after ours: counts added, lists extended up to the cap.
    pub(crate) fn absorb(&mut self, other: Collector) {
        for (k, list) in other.lists.into_iter().enumerate() {
            self.counts[k] += other.counts[k];
            let room = self.max.saturating_sub(self.lists[k].len());
            self.lists[k].extend(list.into_iter().take(room));
        }
    }

    pub(crate) fn finish(self, r: &mut LintReport) {
        for (k, &check) in Check::ALL.iter().enumerate() {
            let count = self.counts[k];
            if count == 0 {
                continue;
            }
            let severity = check.severity();
            match severity {
                Severity::Error => r.errors += count,
                Severity::Warning => r.warnings += count,
                Severity::Note => r.notes += count,
            }
            r.counts.push(CheckCount {
                check,
                severity,
                count,
                listed: self.lists[k].len(),
            });
        }
        r.findings = self.lists.into_iter().flatten().collect();
    }
}
