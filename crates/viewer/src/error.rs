//! Errors of the viewer and the headless renderer.

use thiserror::Error;

/// Why the viewer or a render could not run.
#[derive(Debug, Error)]
pub enum ViewerError {
    /// No GPU adapter (and no software one): nothing can be drawn.
    #[error(
        "no graphics adapter found ({detail}); install a Vulkan driver: on Debian/Ubuntu \
         `apt install mesa-vulkan-drivers libvulkan1` gives a software one (lavapipe)"
    )]
    NoAdapter {
        /// What wgpu said.
        detail: String,
    },
    /// The adapter would not give a device.
    #[error("cannot open the graphics device: {0}")]
    Device(String),
    /// No display to open a window on.
    #[error("cannot open a window ({0}); to render without a display use `kinema render SCENE -o OUT.png`")]
    NoDisplay(String),
    /// The window surface failed.
    #[error("window surface: {0}")]
    Surface(String),
    /// A scene failed to load or validate.
    #[error(transparent)]
    Scene(#[from] kinema_anim::AnimError),
    /// A glTF file failed to load.
    #[error(transparent)]
    Gltf(#[from] kinema_gltf::GltfError),
    /// An image could not be decoded or written.
    #[error("{file}: {message}")]
    Image {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// A file could not be written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// Bad render settings (size, time range, frame rate).
    #[error("{0}")]
    Settings(String),
    /// A glTF animation was picked for a scene, whose objects' clips are in the scene.
    #[error("a scene has no glTF animations to pick; its objects' clips are in the scene")]
    AnimationOfScene,
    /// A glTF camera was picked for a scene, whose camera is in the scene.
    #[error("a scene has no glTF cameras to pick; its camera is in the scene")]
    CameraOfScene,
    /// The file watcher for live reload could not start.
    #[error("cannot watch the files for changes: {0}")]
    Watch(String),
    /// The GPU reported an error while rendering.
    #[error("rendering failed: {0}")]
    Render(String),
}
