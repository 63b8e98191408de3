use options_playground::agents::{Agent, AgentParams, Tables};
use options_playground::grid::{Preset, FOUR_ROOMS_HALLWAYS};
use options_playground::mdp::{Dynamics, Mdp};
use options_playground::options::build_options;
use options_playground::plan::PlanParams;
fn main() {
    let set = std::env::args().nth(1).unwrap();
    let mdp = Mdp::new(
        &Preset::FourRoomsPond.grid(None, 0).unwrap(),
        Dynamics::default(),
    )
    .unwrap();
    let hall: Vec<_> = FOUR_ROOMS_HALLWAYS
        .iter()
        .map(|&c| mdp.state_at(c).unwrap())
        .collect();
    let opts = match set.as_str() {
        "A" => vec![],
        "A+L" => build_options(
            &mdp,
            &[hall[0], hall[1], mdp.destination()],
            50.0,
            PlanParams::default(),
        )
        .unwrap(),
        _ => build_options(&mdp, &hall, 50.0, PlanParams::default()).unwrap(),
    };
    let t = Tables::new(&mdp, true, &opts).unwrap();
    let mut steps = 0u64;
    let st = std::time::Instant::now();
    for k in 0..100 {
        let mut a = Agent::new(&t, AgentParams::default(), k);
        for _ in 0..3000 {
            steps += a.episode().steps as u64;
        }
    }
    println!(
        "{set}: {:.1} M/s",
        steps as f64 / st.elapsed().as_secs_f64() / 1e6
    );
}
