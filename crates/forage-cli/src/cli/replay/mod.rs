//! The replay: `recording.json` (one recorded run, encoded compactly), the self-contained
//! `replay.html` viewer made from it, and its GIF and PNG export through a small rasteriser.

pub mod base64;
pub mod decode;
pub mod raster;
pub mod record;
pub mod view;
