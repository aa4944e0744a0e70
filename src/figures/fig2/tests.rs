//! Fig. 2's unit tests: every label it draws has glyphs in the embedded font.

use super::*;
use crate::figures::style;

#[test]
fn labels_have_glyphs_in_the_embedded_font() {
    for p in FIG2_PANELS {
        assert_eq!(
            style::missing_glyphs(p.label),
            Vec::<char>::new(),
            "{}",
            p.label
        );
    }
    for l in [
        "(R_{T})_{U-opt}",
        "C_{P}^{M}-optimal",
        "range of Π(m)",
        "Re_{cr} = 5·10⁵",
    ] {
        assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
    }
}
