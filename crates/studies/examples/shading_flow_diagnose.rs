//! Diagnoses the shading-flow tracker against the truth (a study: it reads ground truth).
//!
//! ```text
//! cargo run --release -p studies --example shading_flow_diagnose -- SUITE SCENARIO MODE [VARIANT]
//! ```
//!
//! MODE:
//! * `run`: the whole sequence from the frame-0 truth; per frame the mean joint error (deg)
//!   and palm rotation error (deg) of the tracker and of the frozen reference;
//! * `step`: for every frame k, a fresh tracker started at the truth of frame k sees frames k
//!   and k + 1; its joint error at k + 1 against the frozen one (truth k): below 1 means the
//!   forces of one frame move the model towards the truth;
//! * `still`: the same, but frame k is shown twice: any change is drift at rest;
//! * `perturb`: one joint (`SF_JOINT`, or `base_z` for the palm) off by `SF_DEG` degrees at
//!   the truth of frame k, frame k shown four times;
//! * `flow`: Lucas-Kanade at the model's samples against the true image motion;
//! * `edges`: the edge pairs at the truth of every frame against the same frame (every
//!   non-zero force is spurious), split by whether the model's own projection shows
//!   background or another link beyond the contour sample, with the histogram of the raw
//!   normal offsets of the background ones.
//!
//! `SF_SET="dynamics.substeps=40,gains.edge=20"` overrides parameters (dotted paths into
//! the variant's parameters as JSON).

use harness::runner::SequenceSource;
use harness::{SceneSource, Suite};
use kinematics::ParamKind;
use shading_flow::{Params, ShadingFlowFamily};
use std::error::Error;
use std::path::Path;
use track_api::{Family, TrackerInit};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [suite, scenario, mode, rest @ ..] = &args[..] else {
        return Err("usage: shading_flow_diagnose SUITE SCENARIO run|step|still|perturb|flow|edges [VARIANT]".into());
    };
    let variant = rest.first().map_or("shading_flow", String::as_str);
    let params = params_of(variant)?;
    let suite = Suite::load(Path::new(suite))?;
    let source = SceneSource::load(&suite, Some(std::slice::from_ref(scenario)), None)?;
    let seed = source.scenarios()[0].base_seed;
    let sequence = source.render(0, seed)?;
    let truth: Vec<Vec<f64>> = sequence
        .truth()
        .frames
        .iter()
        .map(|f| f.state.clone())
        .collect();
    let model = sequence.model.clone();
    let init_at = |q: &[f64]| TrackerInit {
        model: model.clone(),
        cameras: sequence.cameras.clone(),
        initial_state: Some(q.to_vec()),
        frame_rate_hz: sequence.frame_rate_hz,
        seed,
    };
    let obs = &sequence.observations;
    let n = obs.len();
    match mode.as_str() {
        "run" => {
            let mut t = ShadingFlowFamily.build(&params);
            t.init(&init_at(&truth[0]))?;
            let (mut sum_t, mut sum_f) = (0.0, 0.0);
            let mut per_joint = vec![0.0; model.layout().params().len()];
            let mut per_joint_frozen = vec![0.0; model.layout().params().len()];
            for k in 0..n {
                let e = t.track(&obs[k])?;
                let q = e.state.ok_or("no state")?;
                let (jt, rt) = errors(&model, &truth[k], &q);
                let (jf, rf) = errors(&model, &truth[k], &truth[0]);
                for (i, p) in per_joint.iter_mut().enumerate() {
                    *p += (q[i] - truth[k][i]).abs().to_degrees();
                    per_joint_frozen[i] += (truth[0][i] - truth[k][i]).abs().to_degrees();
                }
                sum_t += jt;
                sum_f += jf;
                println!("{k:3} tracker {jt:6.2} rot {rt:6.2} | frozen {jf:6.2} rot {rf:6.2}");
            }
            println!(
                "mean tracker {:.2} frozen {:.2}",
                sum_t / n as f64,
                sum_f / n as f64
            );
            for (i, p) in model.layout().params().iter().enumerate() {
                if matches!(p.kind, ParamKind::JointAngle(_)) {
                    println!(
                        "  {:12} {:6.2}  frozen {:6.2}",
                        p.name,
                        per_joint[i] / n as f64,
                        per_joint_frozen[i] / n as f64
                    );
                }
            }
        }
        "step" | "still" => {
            let verbose: Option<usize> =
                std::env::var("SF_FRAME").ok().and_then(|v| v.parse().ok());
            let (mut sum_t, mut sum_f) = (0.0, 0.0);
            for k in 0..n - 1 {
                let mut t = ShadingFlowFamily.build(&params);
                t.init(&init_at(&truth[k]))?;
                t.track(&obs[k])?;
                let (next, target) = if mode == "still" {
                    (&obs[k], &truth[k])
                } else {
                    (&obs[k + 1], &truth[k + 1])
                };
                let q = t.track(next)?.state.ok_or("no state")?;
                let (jt, rt) = errors(&model, target, &q);
                let (jf, rf) = errors(&model, target, &truth[k]);
                if verbose == Some(k) {
                    println!("frame {k}: joint, true change, tracker change (deg)");
                    for (i, p) in model.layout().params().iter().enumerate() {
                        if matches!(p.kind, ParamKind::JointAngle(_)) {
                            println!(
                                "  {:12} {:7.2} {:7.2}",
                                p.name,
                                (target[i] - truth[k][i]).to_degrees(),
                                (q[i] - truth[k][i]).to_degrees()
                            );
                        }
                    }
                }
                let kp = &sequence.truth().frames;
                let motion_px = kp[k].keypoints_px[0]
                    .iter()
                    .zip(&kp[(k + 1).min(n - 1)].keypoints_px[0])
                    .filter_map(|(a, b)| Some((a.pixel?, b.pixel?)))
                    .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .fold(0.0, f64::max);
                print!("max keypoint motion {motion_px:5.1} px  ");
                sum_t += jt;
                sum_f += jf;
                println!("{k:3} tracker {jt:6.2} rot {rt:6.2} | frozen {jf:6.2} rot {rf:6.2}");
            }
            println!(
                "mean tracker {:.2} frozen {:.2}",
                sum_t / (n - 1) as f64,
                sum_f / (n - 1) as f64
            );
        }
        "perturb" => {
            // the unit / sign / scale test: start at the truth of frame k with one joint
            // off by SF_DEG degrees, show frame k: does the joint come back?
            let joint = std::env::var("SF_JOINT").unwrap_or_else(|_| "index_j3".into());
            let deg: f64 = std::env::var("SF_DEG")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(5.0);
            let base_turn = joint == "base_z";
            let i = if base_turn {
                model
                    .layout()
                    .params()
                    .iter()
                    .position(|p| matches!(p.kind, ParamKind::BaseQuaternion(0)))
                    .ok_or("no floating base")?
            } else {
                model
                    .layout()
                    .params()
                    .iter()
                    .position(|p| p.name == joint)
                    .ok_or("SF_JOINT: no such joint")?
            };
            for k in (0..n).step_by(6) {
                let mut start = truth[k].clone();
                if base_turn {
                    // turn the palm about the world vertical through its origin
                    let r = nalgebra::UnitQuaternion::from_axis_angle(
                        &nalgebra::Vector3::z_axis(),
                        deg.to_radians(),
                    );
                    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        start[i],
                        start[i + 1],
                        start[i + 2],
                        start[i + 3],
                    ));
                    let t = r * q;
                    start[i..i + 4].copy_from_slice(&[t.w, t.i, t.j, t.k]);
                } else {
                    start[i] += deg.to_radians();
                }
                let mut t = ShadingFlowFamily.build(&params);
                t.init(&init_at(&start))?;
                t.track(&obs[k])?;
                let mut q = Vec::new();
                let mut trace = String::new();
                for _ in 0..4 {
                    q = t.track(&obs[k])?.state.ok_or("no state")?;
                    let e = if base_turn {
                        errors(&model, &truth[k], &q).1
                    } else {
                        (q[i] - truth[k][i]).to_degrees()
                    };
                    trace += &format!(" {e:6.2}");
                }
                let (others, _) = errors(&model, &truth[k], &q);
                println!(
                    "{k:3} {joint} offset {deg:.1} -> after 1..4 frames{trace}   mean joint err {others:.2}"
                );
            }
        }
        "flow" => {
            // Lucas-Kanade as the tracker runs it, at the model's samples of the true pose of
            // frame k, against the true image motion of the same surface points to frame k + 1
            use shading_flow::images::{FrameImages, INTENSITY_SIGMA_PX};
            use shading_flow::segments::{Sampling, SegmentRenderer};
            let blur = vision::filter::GaussianBlur::new(INTENSITY_SIGMA_PX);
            let mut renderer = SegmentRenderer::new(&model);
            let camera = &sequence.cameras[0];
            let sampling = Sampling::of(&params);
            let lk = vision::flow::LkParams {
                window_radius: params.flow.window_radius,
                levels: params.flow.levels,
                max_iterations: 10,
                epsilon_px: 0.03,
                min_eigenvalue: params.flow.min_eigenvalue as f32,
            };
            let (mut all_true, mut all_err, mut all_n) = (0.0, 0.0, 0usize);
            for k in 0..n - 1 {
                let a = FrameImages::of_view(&obs[k].views[0], &blur, params.flow.levels)?;
                let b = FrameImages::of_view(&obs[k + 1].views[0], &blur, params.flow.levels)?;
                let pk = model.forward(&truth[k])?;
                let pn = model.forward(&truth[k + 1])?;
                let view = renderer.view(&model, &pk, camera, &sampling);
                let mut pts = Vec::new();
                let mut truth_flow = Vec::new();
                for smp in &view.interior {
                    let g = a.gradient(smp.pixel).unwrap_or([0.0; 2]);
                    if g[0].hypot(g[1]) <= params.flow.min_gradient {
                        continue;
                    }
                    let w = pn.world_from_link(kinematics::LinkId(smp.link)) * smp.point_in_link;
                    let Some(px) = camera.project(&w) else {
                        continue;
                    };
                    pts.push([smp.pixel[0] as f32, smp.pixel[1] as f32]);
                    truth_flow.push([px.x - smp.pixel[0], px.y - smp.pixel[1]]);
                }
                let zero = vec![[0.0f32; 2]; pts.len()];
                let flows = vision::flow::track_points_with_guesses(
                    &a.pyramid, &b.pyramid, &pts, &zero, &lk,
                );
                let (mut st, mut se, mut sn) = (0.0, 0.0, 0usize);
                for (f, t) in flows.iter().zip(&truth_flow) {
                    if f.status != vision::flow::FlowStatus::Converged {
                        continue;
                    }
                    st += t[0].hypot(t[1]);
                    se += (f64::from(f.flow[0]) - t[0]).hypot(f64::from(f.flow[1]) - t[1]);
                    sn += 1;
                }
                if sn > 0 {
                    println!(
                        "{k:3} samples {sn:4} true flow {:6.2} px  LK error {:6.2} px",
                        st / sn as f64,
                        se / sn as f64
                    );
                }
                all_true += st;
                all_err += se;
                all_n += sn;
            }
            println!(
                "mean true flow {:.2} px, LK error {:.2} px",
                all_true / all_n.max(1) as f64,
                all_err / all_n.max(1) as f64
            );
        }
        "edges" => {
            // the edge forces at the truth of frame k against frame k itself: every non-zero
            // force is spurious; split by whether the model's own projection shows background
            // or another link beyond the contour sample
            use shading_flow::edges::ObservedEdges;
            use shading_flow::segments::{Sampling, SegmentRenderer};
            let mut renderer = SegmentRenderer::new(&model);
            let camera = &sequence.cameras[0];
            let sampling = Sampling::of(&params);
            let mut edges = ObservedEdges::new(&params.edges);
            // [against background, against link]: samples, matched, non-zero, sum |f| (px)
            let mut totals = [[0.0f64; 5]; 2];
            // histogram of the raw normal offset (px, rounded) of matched background samples,
            // axis-aligned and diagonal normals apart
            let mut hist = [[0usize; 25]; 2];
            for k in 0..n {
                let poses = model.forward(&truth[k])?;
                let view = renderer.view(&model, &poses, camera, &sampling);
                let Some(bounds) = view.bounds else { continue };
                edges.detect(obs[k].views[0].grey()?, bounds);
                for s in &view.contour {
                    let w = poses.world_from_link(kinematics::LinkId(s.link)) * s.point_in_link;
                    let Some(px) = camera.project(&w) else {
                        continue;
                    };
                    let c = &mut totals[usize::from(s.against_link)];
                    c[0] += 1.0;
                    if !s.against_link
                        && let Some(dn) = edges.normal_offset([px.x, px.y], &s.normal_px)
                    {
                        let diagonal = s.normal_px.x.abs() > 0.1 && s.normal_px.y.abs() > 0.1;
                        let bin = (dn.round() as i64 + 12).clamp(0, 24) as usize;
                        hist[usize::from(diagonal)][bin] += 1;
                    }
                    if let Some(f) = edges.force([px.x, px.y], &s.normal_px) {
                        c[1] += 1.0;
                        if f.norm() > 0.0 {
                            c[2] += 1.0;
                            c[3] += f.norm();
                        }
                        c[4] += f.dot(&s.normal_px);
                    }
                }
            }
            for (name, h) in ["axis", "diagonal"].iter().zip(&hist) {
                let cells: Vec<String> = (0..25)
                    .filter(|&b| h[b] > 0)
                    .map(|b| format!("{}:{}", b as i64 - 12, h[b]))
                    .collect();
                println!("raw offset, {name} normals: {}", cells.join(" "));
            }
            for (name, c) in ["background", "link"].iter().zip(&totals) {
                println!(
                    "against {name:10}: {:6.0} samples, {:5.1} % matched, {:5.1} % with a force, mean |f| {:.2} px, mean outward {:+.3} px over matched",
                    c[0],
                    100.0 * c[1] / c[0].max(1.0),
                    100.0 * c[2] / c[0].max(1.0),
                    c[3] / c[1].max(1.0),
                    c[4] / c[1].max(1.0)
                );
            }
        }
        other => return Err(format!("unknown mode {other}").into()),
    }
    Ok(())
}

/// The variant's parameters with `SF_SET` applied.
fn params_of(variant: &str) -> Result<Params, Box<dyn Error>> {
    let spec = ShadingFlowFamily
        .variants()
        .into_iter()
        .find(|v| v.id == variant)
        .ok_or_else(|| format!("no variant {variant}"))?;
    let mut json = serde_json::to_value(spec.params)?;
    if let Ok(set) = std::env::var("SF_SET") {
        for item in set.split(',').filter(|s| !s.is_empty()) {
            let (path, value) = item.split_once('=').ok_or("SF_SET: path=value")?;
            let mut node = &mut json;
            for key in path.split('.') {
                node = node
                    .get_mut(key)
                    .ok_or_else(|| format!("SF_SET: no {path}"))?;
            }
            *node = serde_json::from_str(value)
                .unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
        }
    }
    let params: Params = serde_json::from_value(json)?;
    ShadingFlowFamily.validate(&params)?;
    Ok(params)
}

/// Mean joint-angle error and palm rotation error (deg).
fn errors(model: &kinematics::Model, truth: &[f64], q: &[f64]) -> (f64, f64) {
    let mut sum = 0.0;
    let mut count = 0;
    let mut rot = 0.0;
    for (i, p) in model.layout().params().iter().enumerate() {
        match p.kind {
            ParamKind::JointAngle(_) => {
                sum += (q[i] - truth[i]).abs().to_degrees();
                count += 1;
            }
            ParamKind::BaseQuaternion(0) => {
                let dot: f64 = (0..4).map(|j| q[i + j] * truth[i + j]).sum::<f64>().abs();
                let norm: f64 = (0..4).map(|j| q[i + j] * q[i + j]).sum::<f64>().sqrt();
                rot = 2.0 * (dot / norm).min(1.0).acos().to_degrees();
            }
            _ => {}
        }
    }
    (sum / count.max(1) as f64, rot)
}
