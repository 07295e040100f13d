//! Crowd scenes shared by the viewer's benches and tests: paper planes banking around a loop,
//! and Foxes walking and running along fox.ron's path.

use std::path::Path;

use kinema_anim::{Scene, parse_scene};
use kinema_viewer::Content;
use kinema_viewer::content::SceneContent;

/// `count` paper planes on a closed constant-speed loop (follow + banking), each copy
/// `time_step` seconds behind the one before.
pub fn planes(count: u32, time_step: f64) -> String {
    format!(
        r#"(objects: [(
            name: "p", model: Builtin(PaperPlane), scale: 0.5,
            path: (closed: true, keys: [
                (time: 0, position: (12, 3, 0)), (time: 2, position: (6, 5, 9)), (time: 4, position: (-6, 3, 9)),
                (time: 6, position: (-12, 1, 0)), (time: 8, position: (-6, 3, -9)), (time: 10, position: (6, 1, -9)),
                (time: 12, position: (12, 3, 0))]),
            timing: ConstantSpeed, orientation: Follow(bank: (max_deg: 35)),
            copies: (count: {count}, time_step: {time_step}, spread: (2.5, 1.5, 2.5)),
        )])"#
    )
}

/// `count` Foxes (the model at `fox`) along fox.ron's path, Walk and Run cross-faded by path
/// speed and stride-matched, each copy a little behind the one before.
pub fn foxes(fox: &Path, count: u32) -> String {
    format!(
        r#"(objects: [(
            name: "fox", model: File("{}"), scale: 0.02, timing: Keyed, orientation: Follow(),
            path: (closed: true, keys: [
                (time: 0, position: (-4, 0, 1.5)), (time: 2.2, position: (0, 0, 2.5)), (time: 3.6, position: (4, 0, 1.5)),
                (time: 4.4, position: (4.5, 0, -1.5)), (time: 5.2, position: (0, 0, -2.5)), (time: 6.6, position: (-4.5, 0, -1.5)),
                (time: 8.4, position: (-4, 0, 1.5))]),
            clip: (blend: [("Walk", 3.25), ("Run", 5.2)], rate: MatchSpeed()),
            copies: (count: {count}, time_step: 0.0084, spread: (3, 0, 3)),
        )])"#,
        fox.display()
    )
}

/// The scene in `text`, built (model paths relative to the working directory).
pub fn scene(text: &str) -> Scene {
    let spec = parse_scene(text, "crowd").unwrap();
    Scene::build(&spec, "crowd", Path::new(".")).unwrap()
}

/// The scene in `text`, ready for the viewer.
pub fn content(text: &str) -> Content {
    Content::Scene(Box::new(SceneContent::new(scene(text), Path::new("crowd")).unwrap()))
}
