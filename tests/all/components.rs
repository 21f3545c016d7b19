//! Components from outside the crate: a toy formation law registered by name and
//! configured from `control.plugins`, and a toy sensor in place of the standard one, fly
//! a shipped world without any change to the scheduler.

use skyguide::pipeline::MissionSetup;
use skyguide::sim::{
    Component, LawContext, LawError, LawRegistry, Mission, MissionOptions, Rate, Stage, State, Stop,
};
use skyguide::world::World;
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, V2};
use std::path::Path;

/// "Hold the slot with gain k": u_a = ṡ_a + k·(s_a − p_a).
struct HoldSlot {
    slots: Vec<V2>,
    gain: f64,
}

impl FormationLaw for HoldSlot {
    fn name(&self) -> &str {
        "hold"
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        for ((p, c), u) in followers.iter().zip(&self.slots).zip(out.iter_mut()) {
            let (s, v) = (r.slot(*c), r.slot_velocity(*c));
            *u = [
                v[0] + self.gain * (s[0] - p[0]),
                v[1] + self.gain * (s[1] - p[1]),
            ];
        }
        Ok(())
    }
}

#[derive(serde::Deserialize)]
struct HoldConfig {
    gain: f64,
}

fn hold(cx: &LawContext<'_>) -> Result<skyguide::sim::BoxedLaw, LawError> {
    let gain = cx.plugin_config::<HoldConfig>()?.map_or(1.0, |c| c.gain);
    Ok(Box::new(HoldSlot {
        slots: cx.formation.slots[1..].to_vec(),
        gain,
    }))
}

/// A perfect position sensor: the laws read the true positions.
struct ExactPositions {
    rate: Rate,
}

impl Component for ExactPositions {
    fn name(&self) -> &str {
        "exact positions"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        for u in state.uavs.values_mut() {
            u.measured = u.position();
        }
        Ok(())
    }
}

fn narrow_gap_with(control: &str) -> World {
    let src = std::fs::read_to_string(super::world_path("narrow_gap.ron")).unwrap();
    let src = src.replace(
        "formation: (",
        &format!("control: {control},\n    formation: ("),
    );
    World::from_str(&src, Path::new("narrow_gap_hold.ron")).unwrap()
}

#[test]
fn a_toy_law_and_a_toy_sensor_from_outside_fly_narrow_gap() {
    let w = narrow_gap_with(r#"(law: "hold", plugins: {"hold": (gain: 1.0)})"#);
    let setup = super::sim::setup(&w);
    let mut laws = LawRegistry::default();
    laws.register("hold", hold);
    let opts = MissionOptions::new(&w.spec.control.law, 1);
    let mut m = Mission::builder(&setup, &opts)
        .laws(&laws)
        .replace(
            Stage::Sense,
            ExactPositions {
                rate: Rate::every(10),
            },
        )
        .build()
        .unwrap();
    let names: Vec<(Stage, String)> = m
        .components()
        .map(|(s, c)| (s, c.name().to_string()))
        .collect();
    assert!(
        names.contains(&(Stage::Control, "hold".into())),
        "{names:?}"
    );
    assert!(
        names.contains(&(Stage::Sense, "exact positions".into())),
        "{names:?}"
    );
    assert!(
        !names.iter().any(|(_, n)| n == "position sensors"),
        "{names:?}"
    );
    // Through acquisition the toy sensor's readings are what the state holds: right
    // after a sensing tick, the true position one physics step before.
    let dt = m.state().dt;
    while m.time() < 12.0 {
        m.step().unwrap();
        if m.state().tick % 10 == 1 {
            for u in m.state().uavs.values() {
                let (p, v, q) = (u.position(), u.velocity(), u.measured);
                let moved = (p[0] - q[0]).hypot(p[1] - q[1]);
                assert!(
                    moved <= 1.5 * v[0].hypot(v[1]) * dt + 1e-4,
                    "at {:.3} s the reading is {moved} m off",
                    m.time()
                );
            }
        }
    }
    let r = m.run();
    assert!(r.reached_goal && r.collisions == 0, "{r:?}");
    assert_eq!(r.controller, "hold");
    // Exact positions and a slot-tracking law: what is left is the flight lag, well
    // below the noisy mission's 0.04 m.
    assert!(r.numbers.gmae_x < 0.03 && r.numbers.gmae_y < 0.03, "{r:?}");
}

#[test]
fn an_unknown_law_or_a_bad_plugin_section_is_a_clear_error() {
    let w = narrow_gap_with(r#"(plugins: {"hold": (gain: "high")})"#);
    let setup: MissionSetup = super::sim::setup(&w);
    let err = Mission::new(&setup, &MissionOptions::new("hold", 1))
        .err()
        .expect("`hold` is not in the standard registry");
    assert!(
        err.to_string().contains(
            "unknown formation law `hold` (registered: apf, apf_pairwise, rgc, rgc_distributed)"
        ),
        "{err}"
    );
    let mut laws = LawRegistry::default();
    laws.register("hold", hold);
    let opts = MissionOptions::new("hold", 1);
    let err = Mission::builder(&setup, &opts)
        .laws(&laws)
        .build()
        .err()
        .expect("gain must be a number");
    assert!(err.to_string().contains("control.plugins.hold"), "{err}");
}

#[test]
fn the_distributed_form_of_eq_20_flies_the_narrow_gap() {
    let w = World::load("narrow_gap.ron").unwrap();
    let r = Mission::new(
        &super::sim::setup(&w),
        &MissionOptions::new("rgc_distributed", 1),
    )
    .unwrap()
    .run();
    assert!(r.reached_goal && r.collisions == 0, "{r:?}");
    assert_eq!(r.controller, "rgc_distributed");
    assert!(r.numbers.gmae_x < 0.2 && r.numbers.gmae_y < 0.2, "{r:?}");
}
