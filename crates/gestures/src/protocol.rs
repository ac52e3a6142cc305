//! The evaluation protocols of [G] §IV-B/C and [S] §6.2, on trajectories from a source:
//! the generated ground truth ([`run_protocol`]) or what a tracker observed of the same
//! recordings rendered as sequences ([`run_protocol_on`]; the caller renders and tracks).
//!
//! * Cross-validation by subject ([G]: 10 folds, 9 subjects train and 1 tests, 720 / 80
//!   gestures): no subject is ever in both the training and the test set of a fold. The
//!   eight-gesture lexicon.
//! * One-shot learning ([G] §IV-C): fold k trains on repetition 0 of subject k for each of the
//!   ten gestures (Savitzky–Golay-smoothed while the models are built) and tests on every
//!   recording of the other subjects. [differs] [G] tested the two extension gestures on one
//!   subject only (740 tests per fold); here every other subject performs them too
//!   (900 tests per fold with 10 subjects x 10 repetitions).
//! * Window sweep: CONDENSATION's accuracy and per-gesture one-vs-rest (FPR, TPR) for each
//!   window size w (the papers' ROC over w = 10..24), on the same folds.
//!
//! Within a fold everything learned — the feature scale, the rest model, the motion models,
//! every recogniser — comes from the training recordings only; test recordings are cut by the
//! rest-position spotter like a live stream, never by their ground-truth motion span.
//! Nothing here is tuned: the parameters are the defaults of each module.

use crate::error::{GestureError, Result, check_count};
use crate::features::{Channels, FeatureScale, Features, velocities};
use crate::lexicon::{
    EXTENDED_LEXICON, Gesture, LEXICON, LexiconConfig, Sample, Trajectory, generate,
};
use crate::models::{Labelled, MotionModels};
use crate::recogniser::{METHODS, Method, Recogniser, RecogniserConfig};
use crate::results::{MethodResult, ProtocolResults, SpottingSummary, WindowPoint};
use crate::smoothing::SavitzkyGolay;
use crate::spotting::{Cut, RestModel, SpotterConfig, single_gesture};
use crate::stats::{Confusion, Outcome, bootstrap_accuracy_ci};
use crate::{Condensation, Frame};
use seeded::Stream;
use std::time::Instant;

/// Which protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Protocol {
    /// Cross-validation by subject.
    CrossValidation,
    /// One example per gesture.
    OneShot,
}

impl Protocol {
    /// Id in results.json and on the command line.
    pub fn id(self) -> &'static str {
        match self {
            Protocol::CrossValidation => "cv",
            Protocol::OneShot => "one-shot",
        }
    }

    /// The protocol with id `id`.
    pub fn from_id(id: &str) -> Result<Self> {
        match id {
            "cv" => Ok(Protocol::CrossValidation),
            "one-shot" => Ok(Protocol::OneShot),
            _ => Err(GestureError::Unknown {
                kind: "protocol",
                name: id.to_owned(),
                known: "cv, one-shot".to_owned(),
            }),
        }
    }

    /// The gestures it covers.
    pub fn lexicon(self) -> &'static [Gesture] {
        match self {
            Protocol::CrossValidation => &LEXICON,
            Protocol::OneShot => &EXTENDED_LEXICON,
        }
    }
}

/// Where the trajectories come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The generated ground-truth trajectories.
    Truth,
    /// What a tracker made of the recordings rendered as sequences (its id). This room does
    /// not render or track: the caller does, and hands the observed recordings to
    /// [`run_protocol_on`].
    Tracker(String),
}

impl Source {
    /// Id in results.json: `truth` or the tracker's id.
    pub fn id(&self) -> &str {
        match self {
            Source::Truth => "truth",
            Source::Tracker(id) => id,
        }
    }

    /// The source with id `id`: `truth`, or any other id as a tracker's (whether such a
    /// tracker exists is the caller's to check: this room knows no trackers).
    pub fn from_id(id: &str) -> Result<Self> {
        let plausible = !id.is_empty()
            && id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        match id {
            "truth" => Ok(Source::Truth),
            _ if plausible => Ok(Source::Tracker(id.to_owned())),
            _ => Err(GestureError::Unknown {
                kind: "trajectory source",
                name: id.to_owned(),
                known: "truth, or a tracker id (letters, digits, `_`, `-`)".to_owned(),
            }),
        }
    }
}

/// Everything a protocol run depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct ProtocolConfig {
    /// Which protocol.
    pub protocol: Protocol,
    /// Trajectory source.
    pub source: Source,
    /// Root seed (data set, filters, bootstrap).
    pub seed: u64,
    /// Subjects.
    pub subjects: usize,
    /// Repetitions per gesture and subject.
    pub repetitions: usize,
    /// Subjects with reduced range and tremor.
    pub impaired_subjects: usize,
    /// Folds (cross-validation; one-shot uses one per subject up to this many).
    pub folds: usize,
    /// Methods to score.
    pub methods: Vec<Method>,
    /// Recogniser parameters.
    pub recognisers: RecogniserConfig,
    /// Window sizes of the CONDENSATION sweep (empty: no sweep).
    pub windows: Vec<usize>,
    /// Bootstrap resamples for the 95 % intervals.
    pub bootstrap_resamples: usize,
    /// Savitzky–Golay (window, order) applied to training trajectories in one-shot learning.
    pub one_shot_smoothing: (usize, usize),
    /// Spotting.
    pub spotter: SpotterConfig,
    /// The velocity components the features keep ([G] xyz, [S] xy).
    pub channels: Channels,
}

impl ProtocolConfig {
    /// The papers' set-up: 10 subjects (2 impaired) x 10 repetitions, 10 folds, every
    /// method, the sweep over w = 10..24 for cross-validation.
    pub fn paper(protocol: Protocol) -> Self {
        Self {
            protocol,
            source: Source::Truth,
            seed: 1,
            subjects: 10,
            repetitions: 10,
            impaired_subjects: 2,
            folds: 10,
            methods: METHODS.to_vec(),
            recognisers: RecogniserConfig::default(),
            windows: match protocol {
                Protocol::CrossValidation => (10..=24).collect(),
                Protocol::OneShot => Vec::new(),
            },
            bootstrap_resamples: 2000,
            one_shot_smoothing: (9, 2),
            spotter: SpotterConfig::default(),
            channels: Channels::Xyz,
        }
    }

    /// The data set this configuration describes.
    pub fn lexicon_config(&self) -> LexiconConfig {
        LexiconConfig {
            subjects: self.subjects,
            repetitions: self.repetitions,
            impaired_subjects: self.impaired_subjects,
            gestures: self.protocol.lexicon().to_vec(),
            rate_hz: 30.0,
            seed: self.seed,
        }
    }

    fn validate(&self) -> Result<()> {
        self.lexicon_config().validate()?;
        if self.methods.is_empty() {
            return Err(GestureError::Empty {
                what: "method list",
                needed: "name at least one method",
            });
        }
        match self.protocol {
            Protocol::CrossValidation => check_count(
                "folds",
                self.folds,
                2,
                self.subjects,
                "2 to the number of subjects (folds split subjects)",
            )?,
            Protocol::OneShot => {
                check_count("folds", self.folds, 1, 10_000, "at least 1")?;
                check_count(
                    "subjects",
                    self.subjects,
                    2,
                    1000,
                    "at least 2 for one-shot",
                )?;
            }
        }
        for &w in &self.windows {
            check_count("window", w, 2, 200, "2 to 200 frames")?;
        }
        self.recognisers.condensation.validate()
    }
}

/// Sample indices of one fold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fold {
    /// Training recordings.
    pub train: Vec<usize>,
    /// Test recordings.
    pub test: Vec<usize>,
}

/// The folds of `protocol` over `samples`.
pub fn folds(protocol: Protocol, samples: &[Sample], folds: usize) -> Vec<Fold> {
    let subjects = samples.iter().map(|s| s.subject + 1).max().unwrap_or(0);
    let indices = |keep: &dyn Fn(&Sample) -> bool| -> Vec<usize> {
        (0..samples.len()).filter(|&i| keep(&samples[i])).collect()
    };
    match protocol {
        Protocol::CrossValidation => (0..folds)
            .map(|k| Fold {
                train: indices(&|s| s.subject % folds != k),
                test: indices(&|s| s.subject % folds == k),
            })
            .collect(),
        Protocol::OneShot => (0..folds.min(subjects))
            .map(|k| Fold {
                train: indices(&|s| s.subject == k && s.repetition == 0),
                test: indices(&|s| s.subject != k),
            })
            .collect(),
    }
}

/// A recording cut and scaled for recognition.
struct Prepared {
    labelled: Labelled,
    cut: Cut,
    boundary_error: usize,
}

/// What a fold learned from its training recordings.
struct FoldModels {
    lexicon: Vec<Gesture>,
    scale: FeatureScale,
    rest: RestModel,
    train: Vec<Labelled>,
    models: MotionModels,
}

/// Feature index range of the ground-truth motion (velocity i spans positions i, i + 1).
fn motion_features(sample: &Sample, len: usize) -> (usize, usize) {
    let (a, b) = sample.motion_frames;
    (a.saturating_sub(1).min(len), b.saturating_sub(1).min(len))
}

fn raw_features(samples: &[&Sample], smoothing: Option<&SavitzkyGolay>) -> Result<Vec<Features>> {
    samples
        .iter()
        .map(|s| velocities(&s.trajectory, smoothing))
        .collect()
}

fn prepare(sample: &Sample, raw: &[Frame], fm: &FoldModels) -> Result<Prepared> {
    let scaled = fm.scale.apply(raw);
    let ((a, b), cut) = single_gesture(&fm.rest, &scaled)?;
    let (ta, tb) = motion_features(sample, scaled.len());
    let segment = if b - a >= 2 {
        scaled[a..b].to_vec()
    } else {
        scaled
    };
    Ok(Prepared {
        labelled: Labelled {
            gesture: sample.gesture,
            subject: sample.subject,
            features: segment,
        },
        cut,
        boundary_error: a.abs_diff(ta) + b.abs_diff(tb),
    })
}

fn learn_fold(train: &[&Sample], config: &ProtocolConfig) -> Result<FoldModels> {
    let smoothing = match config.protocol {
        Protocol::OneShot => Some(SavitzkyGolay::new(
            config.one_shot_smoothing.0,
            config.one_shot_smoothing.1,
        )?),
        Protocol::CrossValidation => None,
    };
    let raw = raw_features(train, smoothing.as_ref())?;
    let motion: Vec<Features> = train
        .iter()
        .zip(&raw)
        .map(|(s, f)| {
            let (a, b) = motion_features(s, f.len());
            f[a..b].to_vec()
        })
        .collect();
    let scale = FeatureScale::fit(&motion, config.channels)?;
    let scaled: Vec<Features> = raw.iter().map(|f| scale.apply(f)).collect();
    let recordings: Vec<(&[Frame], (usize, usize))> = train
        .iter()
        .zip(&scaled)
        .map(|(s, f)| (f.as_slice(), motion_features(s, f.len())))
        .collect();
    let rest = RestModel::fit(&recordings, config.spotter.clone())?;
    let mut fm = FoldModels {
        lexicon: config.protocol.lexicon().to_vec(),
        scale,
        rest,
        train: Vec::new(),
        models: MotionModels { models: Vec::new() },
    };
    fm.train = train
        .iter()
        .zip(&raw)
        .map(|(s, f)| prepare(s, f, &fm).map(|p| p.labelled))
        .collect::<Result<_>>()?;
    fm.models = MotionModels::build(&fm.train, &fm.lexicon)?;
    Ok(fm)
}

/// A trained recogniser with what its fold learned (feature scale, rest model): it takes a
/// raw recording (rest, gesture, rest), cuts it with the spotter and classifies the gesture.
pub struct Pipeline {
    fold: FoldModels,
    recogniser: Recogniser,
}

impl Pipeline {
    /// Learns `method` from `train` as a protocol fold would.
    pub fn train(train: &[&Sample], method: Method, config: &ProtocolConfig) -> Result<Self> {
        let fold = learn_fold(train, config)?;
        let recogniser = Recogniser::train(
            method,
            &fold.train,
            &fold.models,
            &fold.lexicon,
            &config.recognisers,
        )?;
        Ok(Self { fold, recogniser })
    }

    /// The gesture performed in `trajectory`.
    pub fn recognise(&self, trajectory: &Trajectory, rng: &mut Stream) -> Result<Gesture> {
        let scaled = self.fold.scale.apply(&velocities(trajectory, None)?);
        let ((a, b), _) = single_gesture(&self.fold.rest, &scaled)?;
        let segment = if b - a >= 2 {
            &scaled[a..b]
        } else {
            &scaled[..]
        };
        self.recogniser.classify(segment, rng)
    }
}

/// Outcomes and classification time of one method.
#[derive(Default)]
struct Tally {
    outcomes: Vec<Outcome>,
    elapsed_s: f64,
}

fn condensation_stream(config: &ProtocolConfig, fold: usize, window: usize, s: &Sample) -> Stream {
    Stream::new(
        config.seed,
        &format!(
            "gestures/{}/fold/{fold}/w/{window}/{}/{}/{}",
            config.protocol.id(),
            s.subject,
            s.gesture.id(),
            s.repetition
        ),
    )
}

fn classify_all(
    recogniser: &Recogniser,
    tests: &[(&Sample, Prepared)],
    config: &ProtocolConfig,
    fold: usize,
    window: usize,
    tally: &mut Tally,
) -> Result<()> {
    for (sample, p) in tests {
        let mut rng = condensation_stream(config, fold, window, sample);
        let start = Instant::now();
        let predicted = recogniser.classify(&p.labelled.features, &mut rng)?;
        tally.elapsed_s += start.elapsed().as_secs_f64();
        tally.outcomes.push(Outcome {
            truth: sample.gesture,
            predicted,
        });
    }
    Ok(())
}

/// The confusion matrix of `tally` and the bootstrap 95 % interval of its accuracy, drawn
/// from the stream `gestures/<protocol>/bootstrap/<what>`.
fn scored(
    tally: &Tally,
    lexicon: &[Gesture],
    config: &ProtocolConfig,
    what: &str,
) -> Result<(Confusion, [f64; 2])> {
    let confusion = Confusion::new(lexicon, &tally.outcomes)?;
    let correct: Vec<bool> = tally
        .outcomes
        .iter()
        .map(|o| o.truth == o.predicted)
        .collect();
    let name = format!("gestures/{}/bootstrap/{what}", config.protocol.id());
    let ci = bootstrap_accuracy_ci(&correct, config.bootstrap_resamples, config.seed, &name)?;
    Ok((confusion, ci))
}

fn method_result(
    method: Method,
    tally: &Tally,
    lexicon: &[Gesture],
    config: &ProtocolConfig,
) -> Result<MethodResult> {
    let (confusion, accuracy_ci95) = scored(tally, lexicon, config, method.id())?;
    Ok(MethodResult {
        method: method.id().to_owned(),
        accuracy: confusion.accuracy(),
        accuracy_ci95,
        recall: confusion.recall(),
        ms_per_gesture: 1e3 * tally.elapsed_s / tally.outcomes.len().max(1) as f64,
        tests: tally.outcomes.len(),
        confusion: confusion.counts,
    })
}

fn window_point(
    window: usize,
    tally: &Tally,
    lexicon: &[Gesture],
    config: &ProtocolConfig,
) -> Result<WindowPoint> {
    let (confusion, accuracy_ci95) = scored(tally, lexicon, config, &format!("window/{window}"))?;
    Ok(WindowPoint {
        window,
        accuracy: confusion.accuracy(),
        accuracy_ci95,
        roc: lexicon
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let (fpr, tpr) = confusion.roc_point(i);
                (g.id().to_owned(), [fpr, tpr])
            })
            .collect(),
    })
}

/// Runs a protocol end to end on ground truth: generates the recordings, learns every fold,
/// classifies its test recordings with every method (timed one by one on the calling thread),
/// and scores. A tracker source needs its observed recordings: [`run_protocol_on`].
pub fn run_protocol(config: &ProtocolConfig) -> Result<ProtocolResults> {
    config.validate()?;
    if let Source::Tracker(id) = &config.source {
        return Err(GestureError::NeedsObservations {
            source_id: id.clone(),
        });
    }
    let samples = generate(&config.lexicon_config())?;
    run_on_samples(config, &samples)
}

/// Runs a protocol on `observed`: the recordings of `config.lexicon_config()` in
/// [`generate`]'s order, each trajectory replaced by what the source observed (same rate, in
/// the user frame; at least as long as the recording's motion span). Labels and the motion
/// spans are the recordings' annotations: the training folds learn from them as the papers'
/// hand-labelled training data; test recordings are cut by the spotter only.
pub fn run_protocol_on(config: &ProtocolConfig, observed: &[Sample]) -> Result<ProtocolResults> {
    config.validate()?;
    check_observed(&config.lexicon_config(), observed)?;
    run_on_samples(config, observed)
}

/// Checks `observed` holds the recordings `lexicon` describes, in generation order, with
/// valid trajectories at its rate that cover each motion span.
fn check_observed(lexicon: &LexiconConfig, observed: &[Sample]) -> Result<()> {
    let expected: Vec<(usize, Gesture, usize)> = (0..lexicon.subjects)
        .flat_map(|s| {
            lexicon
                .gestures
                .iter()
                .flat_map(move |&g| (0..lexicon.repetitions).map(move |r| (s, g, r)))
        })
        .collect();
    let mismatch = |index: usize, problem: String, expected: String| {
        Err(GestureError::ObservedMismatch {
            index,
            problem,
            expected,
        })
    };
    if observed.len() != expected.len() {
        return mismatch(
            observed.len().min(expected.len()),
            format!("{} recordings given", observed.len()),
            format!("{} (subjects x gestures x repetitions)", expected.len()),
        );
    }
    for (index, (s, &(subject, gesture, repetition))) in observed.iter().zip(&expected).enumerate()
    {
        if (s.subject, s.gesture, s.repetition) != (subject, gesture, repetition) {
            return mismatch(
                index,
                format!(
                    "subject {} gesture {} repetition {}",
                    s.subject,
                    s.gesture.id(),
                    s.repetition
                ),
                format!(
                    "subject {subject} gesture {} repetition {repetition}",
                    gesture.id()
                ),
            );
        }
        s.trajectory.validate()?;
        if (s.trajectory.rate_hz - lexicon.rate_hz).abs() > 1e-9 {
            return mismatch(
                index,
                format!("rate {} Hz", s.trajectory.rate_hz),
                format!("{} Hz", lexicon.rate_hz),
            );
        }
        if s.trajectory.len() < s.motion_frames.1 {
            return mismatch(
                index,
                format!("{} frames", s.trajectory.len()),
                format!("at least {} (the end of the motion)", s.motion_frames.1),
            );
        }
    }
    Ok(())
}

fn run_on_samples(config: &ProtocolConfig, samples: &[Sample]) -> Result<ProtocolResults> {
    let lexicon = config.protocol.lexicon();
    let mut tallies: Vec<Tally> = config.methods.iter().map(|_| Tally::default()).collect();
    let mut sweep: Vec<Tally> = config.windows.iter().map(|_| Tally::default()).collect();
    let mut spotting = SpottingSummary::default();
    let fold_list = folds(config.protocol, samples, config.folds);
    for (k, fold) in fold_list.iter().enumerate() {
        let train: Vec<&Sample> = fold.train.iter().map(|&i| &samples[i]).collect();
        let fm = learn_fold(&train, config)?;
        let test_samples: Vec<&Sample> = fold.test.iter().map(|&i| &samples[i]).collect();
        let raw = raw_features(&test_samples, None)?;
        let tests = test_samples
            .iter()
            .zip(&raw)
            .map(|(s, f)| prepare(s, f, &fm).map(|p| (*s, p)))
            .collect::<Result<Vec<_>>>()?;
        for (_, p) in &tests {
            spotting.add(p.cut, p.boundary_error);
        }
        for (method, tally) in config.methods.iter().zip(&mut tallies) {
            let r =
                Recogniser::train(*method, &fm.train, &fm.models, lexicon, &config.recognisers)?;
            let window = config.recognisers.condensation.window;
            classify_all(&r, &tests, config, k, window, tally)?;
        }
        for (&window, tally) in config.windows.iter().zip(&mut sweep) {
            let mut c = config.recognisers.condensation.clone();
            c.window = window;
            let r = Recogniser::Condensation(Condensation::new(fm.models.clone(), c)?);
            classify_all(&r, &tests, config, k, window, tally)?;
        }
    }
    Ok(ProtocolResults {
        protocol: config.protocol.id().to_owned(),
        source: config.source.id().to_owned(),
        methods: config
            .methods
            .iter()
            .zip(&tallies)
            .map(|(m, t)| method_result(*m, t, lexicon, config))
            .collect::<Result<_>>()?,
        window_curve: config
            .windows
            .iter()
            .zip(&sweep)
            .map(|(w, t)| window_point(*w, t, lexicon, config))
            .collect::<Result<_>>()?,
        gestures: lexicon.iter().map(|g| g.id().to_owned()).collect(),
        seed: config.seed,
        subjects: config.subjects,
        repetitions: config.repetitions,
        impaired_subjects: config.impaired_subjects,
        folds: fold_list.len(),
        window: config.recognisers.condensation.window,
        spotting: spotting.finish(),
        recognisers: config.recognisers.clone(),
        channels: config.channels,
    })
}
