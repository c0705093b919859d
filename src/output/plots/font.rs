//! The embedded font: DejaVu Sans (Bitstream Vera licence, see fonts/LICENSE-DejaVu.txt), registered
//! once as "sans-serif" so that text renders identically on every machine without system fonts.

use plotters::style::FontStyle;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub const FAMILY: &str = "sans-serif";

pub fn ensure_registered() {
    REGISTER.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            if plotters::style::register_font(FAMILY, style, FONT).is_err() {
                panic!("embedded DejaVu Sans does not parse");
            }
        }
    });
}
