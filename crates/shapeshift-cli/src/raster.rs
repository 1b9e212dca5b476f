//! PNG from the SVG drawing: the same picture, rasterised with resvg, its text set in
//! DejaVu Sans shipped inside the binary (the `dejavu` crate), so a machine with no fonts
//! installed draws the same letters.

use resvg::{tiny_skia, usvg};
use std::sync::{Arc, OnceLock};

/// The font database: DejaVu Sans (regular and bold), nothing from the system.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.load_font_data(dejavu::sans::bold().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        db.set_serif_family("DejaVu Sans");
        db.set_monospace_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// The SVG `svg` as PNG bytes, at its own size in pixels.
pub fn png(svg: &str) -> anyhow::Result<Vec<u8>> {
    let opt = usvg::Options { font_family: "DejaVu Sans".into(), fontdb: fonts(), ..Default::default() };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| anyhow::anyhow!("the picture is not valid SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| anyhow::anyhow!("the picture has no area ({}x{})", size.width(), size.height()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| anyhow::anyhow!("cannot encode the PNG: {e}"))
}
