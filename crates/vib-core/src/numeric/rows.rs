//! The output-row schedule: a row at t0, at each exact multiple t0 + k*every
//! before t_end (computed by multiplication, not accumulation), and a last
//! row at t_end exactly; without `every`, a row after every step.

/// Which rows are still due.
pub(crate) struct RowSchedule {
    t0: f64,
    t_end: f64,
    every: Option<f64>,
    /// Index k of the next multiple t0 + k*every to emit.
    next_multiple: u64,
}

impl RowSchedule {
    /// A schedule for a run from `t0` to `t_end`.
    pub(crate) fn new(t0: f64, t_end: f64, every: Option<f64>) -> Self {
        RowSchedule {
            t0,
            t_end,
            every,
            next_multiple: 1,
        }
    }

    /// The time of the next multiple row that comes before `t_end`, if any.
    /// A multiple within 1e-9*every of `t_end` is left to the final row.
    pub(crate) fn next_multiple_time(&self) -> Option<f64> {
        let every = self.every?;
        // u64 -> f64 is exact far beyond any reachable row count.
        let time = self.t0 + self.next_multiple as f64 * every;
        (time < self.t_end - 1e-9 * every).then_some(time)
    }

    /// Emits the multiples in `(t_old, t_new]` of one step, evaluating the
    /// state with `state_at` (dense output); without `every`, emits
    /// `(t_new, y_new)` unless `t_new` is the end (the final row covers it).
    pub(crate) fn emit_step(
        &mut self,
        t_new: f64,
        y_new: &[f64],
        buffer: &mut [f64],
        mut state_at: impl FnMut(f64, &mut [f64]),
        out: &mut dyn FnMut(f64, &[f64]),
    ) {
        if self.every.is_none() {
            if t_new < self.t_end {
                out(t_new, y_new);
            }
            return;
        }
        while let Some(time) = self.next_multiple_time() {
            if time > t_new {
                break;
            }
            if time == t_new {
                out(time, y_new);
            } else {
                state_at(time, buffer);
                out(time, buffer);
            }
            self.next_multiple += 1;
        }
    }

    /// For fixed-step methods: emits the row after step `step_index`
    /// (1-based, ending at `t_step`) when it is due; `steps_per_row` is
    /// every/dt (ignored without `every`, where every step before the end
    /// gives a row).
    pub(crate) fn emit_fixed(
        &mut self,
        step_index: u64,
        steps_per_row: u64,
        t_step: f64,
        y_new: &[f64],
        out: &mut dyn FnMut(f64, &[f64]),
    ) {
        if self.every.is_none() {
            if t_step < self.t_end {
                out(t_step, y_new);
            }
            return;
        }
        if !step_index.is_multiple_of(steps_per_row.max(1)) {
            return;
        }
        if let Some(time) = self.next_multiple_time() {
            out(time, y_new);
            self.next_multiple += 1;
        }
    }

    /// The final row at `t_end`.
    pub(crate) fn finish(&self, y_end: &[f64], out: &mut dyn FnMut(f64, &[f64])) {
        out(self.t_end, y_end);
    }
}
