//! Real maps as worlds: ROS map_server and MovingAI grids traced into simple polygons.

mod error;
mod grid;
mod image;
mod map;
mod movingai;
mod pgm;
mod png_image;
mod ros;
mod trace;

pub use error::MapError;
pub use grid::{OccupancyGrid, MAX_CELLS};
pub use image::{decode_image, load_image, Image, MAX_IMAGE_BYTES};
pub use map::{is_map_path, load_map, Map, MapKind, MapOptions, DEFAULT_TOLERANCE_MOVINGAI, DEFAULT_TOLERANCE_ROS};
pub use movingai::{check_scen, load_movingai, load_scen, parse_map, parse_scen, ScenQuery};
pub use pgm::decode_pgm;
pub use png_image::decode_png;
pub use ros::{load_ros, parse_yaml, read_yaml, RosMapMeta, RosMode};
pub use trace::{outline, pieces, polygons, simplify, Piece, MAX_SPAN};
