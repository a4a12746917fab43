//! Uncertainty studies (`vib sample`, §3.10): N parameter sets drawn from
//! the given distributions (normal, uniform, lognormal, in the parameters'
//! declared units) and each analysed at the equilibrium branch nearest
//! `--at` (found at the nominal parameters and followed to each sample);
//! then the statistics of every mode's ω_n, f_n and ζ, the probability of
//! each stability label with its Wilson score interval, and the Spearman
//! rank correlation of each parameter with each ω_n ([`stats`]).
//!
//! Sample `i` is drawn from its own ChaCha12 generator (`rand`'s `StdRng`)
//! keyed by (seed, i): the draws do not depend on which thread takes which
//! sample, nor on the shard the sample falls in. A shard (`--shard I/K`)
//! analyses only its contiguous part of the indices 0…N−1; the results of
//! all shards, merged in index order, are the samples of one run, and the
//! statistics computed from them are the one run's exactly. The model is
//! derived once ([`crate::analysis::study::Study`]).

pub mod stats;

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution as _, LogNormal, Normal, Uniform};
use rayon::prelude::*;

use super::study::{PointLabel, Study, StudyError, classify_with_modes};

pub use stats::{LabelShare, ModeSummary, Statistics, Summary, summarise};

/// Most samples one run (or one shard) analyses and keeps.
pub const MAX_SAMPLES_PER_RUN: u64 = 10_000_000;

/// A parameter's distribution, in its declared unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistributionKind {
    /// `normal(MEAN, SD)`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// `uniform(LO, HI)`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// `lognormal(MEAN, SD)`: the mean and standard deviation of the value
    /// itself (not of its logarithm).
    LogNormal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

/// `--dist NAME=DIST`.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    /// The parameter.
    pub name: String,
    /// Its distribution.
    pub kind: DistributionKind,
}

impl std::fmt::Display for DistributionKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = super::format::format_round_trip;
        match self {
            DistributionKind::Normal { mean, sd } => write!(f, "normal({}, {})", n(*mean), n(*sd)),
            DistributionKind::Uniform { lo, hi } => write!(f, "uniform({}, {})", n(*lo), n(*hi)),
            DistributionKind::LogNormal { mean, sd } => {
                write!(f, "lognormal({}, {})", n(*mean), n(*sd))
            }
        }
    }
}

impl DistributionKind {
    /// Parses `normal(100, 5)`, `uniform(0.9, 1.1)`, `lognormal(1, 0.1)`.
    pub fn parse(text: &str) -> Result<DistributionKind, String> {
        let text = text.trim();
        let (name, rest) = text
            .split_once('(')
            .ok_or_else(|| format!("'{text}' is not DIST(A, B)"))?;
        let inner = rest
            .strip_suffix(')')
            .ok_or_else(|| format!("'{text}' lacks its closing parenthesis"))?;
        let numbers: Vec<f64> = inner
            .split(',')
            .map(|p| {
                p.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("'{}' in '{text}' is not a number", p.trim()))
            })
            .collect::<Result<_, _>>()?;
        let [a, b] = numbers.as_slice() else {
            return Err(format!("'{text}' needs two numbers"));
        };
        let (a, b) = (*a, *b);
        if !a.is_finite() || !b.is_finite() {
            return Err(format!("'{text}': the numbers must be finite"));
        }
        match name.trim() {
            "normal" if b > 0.0 => Ok(DistributionKind::Normal { mean: a, sd: b }),
            "normal" => Err(format!("'{text}': the standard deviation must be positive")),
            "uniform" if b > a => Ok(DistributionKind::Uniform { lo: a, hi: b }),
            "uniform" => Err(format!("'{text}': HI must be above LO")),
            "lognormal" if a > 0.0 && b > 0.0 => Ok(DistributionKind::LogNormal { mean: a, sd: b }),
            "lognormal" => Err(format!(
                "'{text}': the mean and standard deviation must be positive"
            )),
            other => Err(format!(
                "unknown distribution '{other}': use normal(MEAN, SD), uniform(LO, HI) or lognormal(MEAN, SD)"
            )),
        }
    }
}

/// A sampler of one distribution.
enum Sampler {
    Normal(Normal<f64>),
    Uniform(Uniform<f64>),
    LogNormal(LogNormal<f64>),
}

impl Sampler {
    fn new(kind: DistributionKind) -> Option<Sampler> {
        Some(match kind {
            DistributionKind::Normal { mean, sd } => Sampler::Normal(Normal::new(mean, sd).ok()?),
            DistributionKind::Uniform { lo, hi } => Sampler::Uniform(Uniform::new(lo, hi).ok()?),
            DistributionKind::LogNormal { mean, sd } => {
                Sampler::LogNormal(LogNormal::from_mean_cv(mean, sd / mean).ok()?)
            }
        })
    }

    fn draw(&self, rng: &mut StdRng) -> f64 {
        match self {
            Sampler::Normal(d) => d.sample(rng),
            Sampler::Uniform(d) => d.sample(rng),
            Sampler::LogNormal(d) => d.sample(rng),
        }
    }
}

/// `--shard I/K`: part I (1-based) of K.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which part, 1 ≤ index ≤ count.
    pub index: u64,
    /// How many parts.
    pub count: u64,
}

impl Shard {
    /// The sample indices of this part of `n`: a contiguous range.
    pub fn range(&self, n: u64) -> std::ops::Range<u64> {
        let at = |k: u64| (u128::from(n) * u128::from(k) / u128::from(self.count.max(1))) as u64;
        at(self.index.saturating_sub(1))..at(self.index)
    }
}

/// One mode's values in one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeValues {
    /// ω_n (rad/s).
    pub omega_n: Option<f64>,
    /// f_n (Hz).
    pub f_n: Option<f64>,
    /// ζ.
    pub zeta: Option<f64>,
}

/// The analysis of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleResult {
    /// The sample's index in 0…N−1.
    pub index: u64,
    /// The drawn values in SI, in the order of the distributions.
    pub parameters: Vec<f64>,
    /// The stability label at the followed equilibrium.
    pub label: PointLabel,
    /// The modes, as `analyze` orders them.
    pub modes: Vec<ModeValues>,
}

/// A sampling run (or a shard of one, or shards merged).
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRun {
    /// The model's title.
    pub title: Option<String>,
    /// N, all shards together.
    pub n: u64,
    /// The seed.
    pub seed: u64,
    /// The distributions, in the order given.
    pub distributions: Vec<Distribution>,
    /// The parameters' declared units (for the text).
    pub units: Vec<String>,
    /// The shard, for a part of a run.
    pub shard: Option<Shard>,
    /// The samples analysed, in index order.
    pub samples: Vec<SampleResult>,
    /// The equilibrium followed, at the nominal parameters (SI).
    pub equilibrium: Option<Vec<f64>>,
    /// The coordinates' names.
    pub coordinates: Vec<String>,
}

/// Why sampling could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// The study could not start, or a distribution names no parameter.
    #[error("{0}")]
    Study(#[from] StudyError),
    /// A parameter has two distributions.
    #[error("'{0}' has more than one --dist")]
    Repeated(String),
    /// A distribution cannot be sampled.
    #[error("--dist {0}: cannot be sampled")]
    Distribution(String),
    /// One run (or shard) would hold more samples than fit in memory.
    #[error(
        "{0} samples in one run: at most {MAX_SAMPLES_PER_RUN}; split the run with --shard I/K"
    )]
    TooMany(u64),
    /// The shard is not I/K with 1 ≤ I ≤ K.
    #[error("--shard {index}/{count}: I must be between 1 and K")]
    Shard {
        /// I.
        index: u64,
        /// K.
        count: u64,
    },
}

/// The ChaCha12 generator of sample `index`: keyed by (seed, index).
fn generator(seed: u64, index: u64) -> StdRng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&index.to_le_bytes());
    StdRng::from_seed(key)
}

/// What the run needs besides the model.
pub struct SampleRequest<'a> {
    /// The distributions.
    pub distributions: &'a [Distribution],
    /// N.
    pub n: u64,
    /// The seed.
    pub seed: u64,
    /// The part of the run, if any.
    pub shard: Option<Shard>,
    /// The point whose nearest equilibrium is followed (SI).
    pub at: &'a [f64],
}

/// Draws and analyses the samples of `request` (all, or the shard's).
pub fn sample(
    model: &crate::model::Model,
    request: &SampleRequest,
) -> Result<SampleRun, SampleError> {
    if let Some(shard) = request.shard
        && (shard.index == 0 || shard.index > shard.count)
    {
        return Err(SampleError::Shard {
            index: shard.index,
            count: shard.count,
        });
    }
    let range = match request.shard {
        Some(shard) => shard.range(request.n),
        None => 0..request.n,
    };
    let count = range.end.saturating_sub(range.start);
    if count > MAX_SAMPLES_PER_RUN {
        return Err(SampleError::TooMany(count));
    }
    let study = Study::new(model)?;
    let mut indices = Vec::with_capacity(request.distributions.len());
    let mut samplers = Vec::with_capacity(request.distributions.len());
    let mut units = Vec::with_capacity(request.distributions.len());
    for d in request.distributions {
        let index = study.parameter_index(&d.name)?;
        if indices.contains(&index) {
            return Err(SampleError::Repeated(d.name.clone()));
        }
        indices.push(index);
        let param = model.params.get(index);
        let scale = param.map_or(1.0, |p| p.unit_scale);
        units.push(param.map_or(String::new(), |p| p.unit.clone()));
        let sampler = Sampler::new(d.kind)
            .ok_or_else(|| SampleError::Distribution(format!("{}={}", d.name, d.kind)))?;
        samplers.push((sampler, scale));
    }
    let mut ws = study.workspace();
    let nominal = study.base();
    let equilibrium = study.nearest_equilibrium(&mut ws, &nominal, request.at);
    let from = equilibrium.clone().unwrap_or_else(|| request.at.to_vec());
    let reach = study.reach();
    let names = study.names().to_vec();
    let samples: Vec<SampleResult> = range
        .into_par_iter()
        .map_init(
            || study.workspace(),
            |ws, index| {
                let mut rng = generator(request.seed, index);
                let drawn: Vec<f64> = samplers
                    .iter()
                    .map(|(s, scale)| s.draw(&mut rng) * scale)
                    .collect();
                let changes: Vec<(usize, f64)> =
                    indices.iter().copied().zip(drawn.iter().copied()).collect();
                let set = study.parameters(&changes);
                let (label, modes) = match study.follow(ws, &set, &from, reach) {
                    Some((_, true)) => (
                        PointLabel::Stability(super::Stability::Undetermined),
                        Vec::new(),
                    ),
                    Some((q, false)) => match study.matrices(ws, &q, &set) {
                        Some(matrices) => classify_with_modes(&matrices, &names),
                        None => (PointLabel::NoEquilibrium, Vec::new()),
                    },
                    None => (PointLabel::NoEquilibrium, Vec::new()),
                };
                SampleResult {
                    index,
                    parameters: drawn,
                    label,
                    modes: modes
                        .iter()
                        .map(|m| ModeValues {
                            omega_n: m.omega_n,
                            f_n: m.f_n,
                            zeta: m.zeta,
                        })
                        .collect(),
                }
            },
        )
        .collect();
    Ok(SampleRun {
        title: model.title.clone(),
        n: request.n,
        seed: request.seed,
        distributions: request.distributions.to_vec(),
        units,
        shard: request.shard,
        samples,
        equilibrium,
        coordinates: names,
    })
}

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// No shard given.
    #[error("no shards to merge")]
    Empty,
    /// Shards of different runs.
    #[error("the shards are of different runs ({0} differs)")]
    Different(&'static str),
    /// A sample is missing or given twice.
    #[error("sample {0} is {1}")]
    Coverage(u64, &'static str),
}

/// Merges shards of one run (any order) into the run: the samples in
/// index order, every index 0…N−1 exactly once.
pub fn merge(mut shards: Vec<SampleRun>) -> Result<SampleRun, MergeError> {
    let first = shards.first().ok_or(MergeError::Empty)?;
    let (n, seed) = (first.n, first.seed);
    let distributions = first.distributions.clone();
    for s in &shards {
        if s.n != n {
            return Err(MergeError::Different("n"));
        }
        if s.seed != seed {
            return Err(MergeError::Different("seed"));
        }
        if s.distributions != distributions {
            return Err(MergeError::Different("the distributions"));
        }
        if s.coordinates != first.coordinates {
            return Err(MergeError::Different("the coordinates"));
        }
    }
    let mut all: Vec<SampleResult> = shards
        .iter_mut()
        .flat_map(|s| s.samples.drain(..))
        .collect();
    all.sort_by_key(|s| s.index);
    for (expected, s) in (0..n).zip(&all) {
        if s.index < expected {
            return Err(MergeError::Coverage(s.index, "given twice"));
        }
        if s.index > expected {
            return Err(MergeError::Coverage(expected, "missing"));
        }
    }
    if (all.len() as u64) < n {
        return Err(MergeError::Coverage(all.len() as u64, "missing"));
    }
    if (all.len() as u64) > n {
        return Err(MergeError::Coverage(n, "beyond N"));
    }
    let first = shards.swap_remove(0);
    Ok(SampleRun {
        shard: None,
        samples: all,
        ..first
    })
}
