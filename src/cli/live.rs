//! `crab --plan P -1 DEV ...`: a live match on the real pitch, camera, radios and console.

use std::process::ExitCode;

use anyhow::Result;

use super::{
    Cli, MatchConfig, Side, TeamColor, load_pitch, load_plan, load_world, open_radios, record,
    start_console,
};

/// The live run's vision: camera 0 when `--camera` is not given, as the
/// 2016 system did, nothing for `--camera none`; a source that does not
/// open is an error before the run starts.
fn open_camera(
    spec: Option<&str>,
    pitch: &crate::world::Pitch,
) -> Result<Option<(String, crate::vision::plugin::VisionPlugin)>> {
    let spec = match spec {
        None => "0",
        Some(s) if s.eq_ignore_ascii_case("none") => return Ok(None),
        Some(s) => s,
    };
    let first = crate::vision::source::open(spec, &pitch.spec.capture, true).map_err(|e| {
        let hint = if crate::vision::source::is_camera(spec) {
            "list the cameras with `ls /dev/video*` and give one, e.g. --camera /dev/video1"
        } else {
            "give a camera number, a video, an image or a glob of images"
        };
        anyhow::anyhow!("--camera: {e}; {hint}, or --camera none to play without vision")
    })?;
    let plugin = crate::vision::plugin::VisionPlugin::opened(first, spec.to_string(), pitch);
    Ok(Some((spec.to_string(), plugin)))
}

/// Run a live match until the operator quits.
pub fn run(cli: &Cli) -> Result<ExitCode> {
    let config = MatchConfig::resolve(cli)?;
    let plan = match &config.plan {
        Some(path) => Some(crate::plan::reload::ActivePlan::new(
            load_plan(path)?,
            Some(path.clone()),
        )),
        None => None,
    };
    let pitch = load_pitch(config.pitch.as_ref())?;
    let params = load_world(cli.world.as_deref())?;
    let camera = open_camera(cli.camera.as_deref(), &pitch)?;
    // The profile says whether the links may send the extensions.
    let extensions = match &cli.robot_profile {
        Some(path) => crate::firmware::profile::load(path)?.extensions,
        None => false,
    };
    let link = crate::comms::LinkConfig {
        extensions,
        ..crate::comms::LinkConfig::default()
    };
    let radios = open_radios(&config, link)?;
    let console = start_console(cli)?;
    println!("{}", config.summary());
    for (robot, radio) in &radios.0 {
        let state = if radio.connected() {
            "open"
        } else {
            "not answering"
        };
        println!(
            "{} radio:     {state}, speaking to target {robot}",
            robot.name()
        );
    }
    let color = config.color.unwrap_or(TeamColor::Blue);
    let goal = config.goal.unwrap_or(Side::Left);
    // Printed once the app is built: the console then has its camera.
    let banner = format!(
        "\ncontrol loop at {} ticks a second on {}; we are {color:?}, defending the {goal:?} goal.\n\
         {}\n{}",
        params.tick_rate,
        pitch.spec.name,
        match &camera {
            Some((spec, _)) => format!("Vision reads {spec}."),
            None =>
                "--camera none: nothing is seen, so the planner has nothing to act on.".to_string(),
        },
        crate::world::operator::HELP
    );
    let setup = crate::app::MatchSetup {
        color,
        goal,
        pitch,
        params,
        radios,
        plan,
        camera: camera.map(|(_, plugin)| plugin),
    };
    let info = crate::record::plugin::MatchInfo {
        ours: Some(color),
        our_goal: goal.name().to_string(),
        source: "live".into(),
        seed: None,
        pitch_ron: ron::to_string(&setup.pitch.spec).unwrap_or_default(),
        world_ron: ron::to_string(&setup.params).unwrap_or_default(),
        extensions,
    };
    let recording = record::start_outputs(
        &cli.record,
        &cli.foxglove,
        &info,
        setup.plan.as_ref(),
        record::now_ns(),
    )?;
    let mut app = crate::app::live_app(setup);
    if let Some(r) = recording {
        app.add_plugins(r);
    }
    if let Some(c) = console {
        app.add_plugins(crate::console::plugin::ConsolePlugin::new(c));
    }
    println!("{banner}");
    let exit = app.run();
    Ok(if exit.is_success() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
