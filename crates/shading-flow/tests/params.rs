//! Parameters: the six variants, and invalid sets refused with the field named.

use shading_flow::{Params, ShadingFlowFamily, ShadingUse};
use track_api::{Family, Variant};

#[test]
fn the_six_variants_have_their_fixed_ids_and_valid_parameters() {
    let ids: Vec<&str> = ShadingFlowFamily.variants().iter().map(|v| v.id).collect();
    assert_eq!(
        ids,
        [
            "shading_flow",
            "shading_flow_edges",
            "shading_flow_lk",
            "shading_flow_edges_lk",
            "shading_flow_everywhere",
            "shading_flow_augmented"
        ]
    );
    let all = Variant::all_of(ShadingFlowFamily).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(all.len(), 6);
    assert_eq!(all[0].card().init.label(), "initialised from ground truth");
}

#[test]
fn invalid_parameters_are_refused_naming_the_field() {
    let base = Params::default();
    let cases: Vec<(Params, &str)> = vec![
        (
            Params {
                cues: shading_flow::Cues {
                    edges: false,
                    flow: false,
                    shading: ShadingUse::Off,
                },
                ..base
            },
            "cues",
        ),
        (
            Params {
                shading: shading_flow::params::ShadingSettings {
                    alpha: 1.0,
                    ..base.shading
                },
                ..base
            },
            "shading.alpha",
        ),
        (
            Params {
                dynamics: shading_flow::params::DynamicsSettings {
                    substeps: 0,
                    ..base.dynamics
                },
                ..base
            },
            "dynamics.substeps",
        ),
        (
            Params {
                dynamics: shading_flow::params::DynamicsSettings {
                    passes: 0,
                    ..base.dynamics
                },
                ..base
            },
            "dynamics.passes",
        ),
        (
            Params {
                dynamics: shading_flow::params::DynamicsSettings {
                    settle_px: -1.0,
                    ..base.dynamics
                },
                ..base
            },
            "dynamics.settle_px",
        ),
        (
            Params {
                gains: shading_flow::params::Gains {
                    edge: f64::NAN,
                    ..base.gains
                },
                ..base
            },
            "gains.edge",
        ),
        (
            Params {
                edges: shading_flow::params::EdgeSettings {
                    canny_high: 0.001,
                    ..base.edges
                },
                ..base
            },
            "edges.canny_high",
        ),
        (
            Params {
                dynamics: shading_flow::params::DynamicsSettings {
                    joint_stiffness: 100.0,
                    ..base.dynamics
                },
                ..base
            },
            "dynamics.joint_stiffness",
        ),
        (
            Params {
                edges: shading_flow::params::EdgeSettings {
                    dead_zone_px: -1.0,
                    ..base.edges
                },
                ..base
            },
            "edges.dead_zone_px",
        ),
        (
            Params {
                flow: shading_flow::params::FlowSettings {
                    window_radius: 0,
                    ..base.flow
                },
                ..base
            },
            "flow.window_radius",
        ),
    ];
    for (params, field) in cases {
        let err = ShadingFlowFamily.validate(&params).err();
        assert!(
            err.as_ref().is_some_and(|e| e.field == field),
            "{field}: {err:?}"
        );
    }
    // as data: a misspelt field is refused by serde, naming it
    let variant = &Variant::all_of(ShadingFlowFamily).unwrap_or_else(|e| panic!("{e}"))[0];
    let mut json = serde_json::to_value(base).unwrap_or_default();
    json["gains"]["edges"] = serde_json::json!(1.0);
    let refused = variant.with_parameters("custom", &json).err();
    assert!(refused.is_some_and(|e| e.to_string().contains("edges")));
}
