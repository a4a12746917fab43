//! `simulate` with `every` and `t_end` given, where the modes decide only
//! the coarse-rows note: they are found on another thread while the run
//! starts, and the rows wait for the notes. The sink still sees the notes,
//! then the header, then every row in order, and the rows and notes are
//! those of the interpreter's run (no background code, no energies' code).

use vib::analysis::simulation::{CollectedRows, Note, RowSink, Settings, simulate};
use vib::numeric::Method;
use vib::symbolic::Backend;

/// What a sink was told, in order.
#[derive(Debug, Default)]
struct Events {
    notes: Option<Vec<Note>>,
    /// Rows received before the header, and rows received before the notes.
    early: usize,
    header: Option<Vec<String>>,
    rows: CollectedRows,
}

impl RowSink for Events {
    fn before_run(&mut self, notes: &[Note]) {
        assert!(self.header.is_none(), "the notes come before the header");
        self.notes = Some(notes.to_vec());
    }

    fn header(&mut self, columns: &[String], t_end: f64) {
        assert!(self.notes.is_some(), "the header comes after the notes");
        self.header = Some(columns.to_vec());
        self.rows.header(columns, t_end);
    }

    fn row(&mut self, values: &[f64]) {
        if self.header.is_none() || self.notes.is_none() {
            self.early += 1;
        }
        self.rows.row(values);
    }
}

fn run(name: &str, every: f64, backend: Backend) -> (Events, Vec<Note>) {
    vib::install_jit();
    let source = crate::common::example_source(name);
    let model = vib::model::check_source(&source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(20.0),
        every: Some(every),
        linear_about: None,
        backend,
    };
    let mut events = Events::default();
    let run = simulate(&model, &settings, &mut events).unwrap_or_else(|e| panic!("{e}"));
    (events, run.notes)
}

#[test]
fn the_notes_come_before_the_header_and_the_rows_as_the_interpreter_gives_them() {
    for (name, every, coarse) in [
        ("double_pendulum.vib", 0.5, true),
        ("double_pendulum.vib", 0.01, false),
        ("pendulum_nonlinear.vib", 0.02, false),
        ("jeffcott_rotor.vib", 1.0, true),
    ] {
        let (native, notes) = run(name, every, Backend::Native);
        let (interpreted, interpreted_notes) = run(name, every, Backend::Interpreter);
        assert_eq!(
            native.early, 0,
            "{name}: every row after the notes and header"
        );
        assert_eq!(
            native.notes.as_ref(),
            Some(&notes),
            "{name}: the notes said are the run's"
        );
        assert_eq!(notes, interpreted_notes, "{name}: the notes");
        let coarse_note = notes.iter().any(|n| matches!(n, Note::CoarseRows { .. }));
        assert_eq!(coarse_note, coarse, "{name} every {every}: {notes:?}");
        let rows = native.rows.rows.len();
        assert_eq!(
            rows,
            (20.0 / every).round() as usize + 1,
            "{name}: every row"
        );
        let bits = |events: &Events| -> Vec<Vec<u64>> {
            let rows = events.rows.rows.iter();
            rows.map(|r| r.iter().map(|x| x.to_bits()).collect())
                .collect()
        };
        assert_eq!(bits(&native), bits(&interpreted), "{name}: the rows' bits");
        assert_eq!(native.header, interpreted.header);
    }
}
