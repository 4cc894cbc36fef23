//! The scene's colours, in one place for every renderer: the browser's canvas
//! (`web::render`) and the Python package's RGB frames (`python/src/render.rs`). A floor is drawn
//! by its own two bands, whatever their mu: the lower one as slippery, the higher as rough, one mu
//! as even; so a rough band of 0.45 beside 0.3 reads as rough, and swapped bands swap colours.
//! The box paths take the colour of the band under them, apart from the lab's pane colours (blue
//! and orange) and from the goal's green, at 3:1 or more against both band fills (the contrast
//! WCAG asks of graphics; the unit test below measures it).

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// What a floor's band is, by its mu against the other band's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Band {
    /// The band of lower mu.
    Slippery,
    /// The band of higher mu.
    Rough,
    /// A floor of one mu.
    Even,
}

impl Band {
    /// The band of friction `mu` on a floor of `mu_below` and `mu_above`.
    pub fn of(mu: f64, mu_below: f64, mu_above: f64) -> Band {
        if mu_below == mu_above {
            Band::Even
        } else if mu <= mu_below.min(mu_above) {
            Band::Slippery
        } else {
            Band::Rough
        }
    }

    /// The band's fill.
    pub fn fill(self) -> Rgb {
        match self {
            Band::Slippery => [0xd9, 0xee, 0xf7],
            Band::Rough => [0xe2, 0xb4, 0x7c],
            Band::Even => [0xe6, 0xe2, 0xda],
        }
    }

    /// The colour of a box path over the band.
    pub fn path(self) -> Rgb {
        match self {
            Band::Slippery => [0x00, 0x66, 0x5c],
            Band::Rough => [0x6d, 0x21, 0x77],
            Band::Even => [0x3d, 0x44, 0x54],
        }
    }

    /// The band's name in a legend.
    pub fn name(self) -> &'static str {
        match self {
            Band::Slippery => "slippery",
            Band::Rough => "rough",
            Band::Even => "floor",
        }
    }
}

/// The walls.
pub const WALL: Rgb = [0x22, 0x22, 0x22];
/// Obstacles.
pub const OBSTACLE: Rgb = [0x77, 0x77, 0x77];
/// The goal (region or circle), dashed.
pub const GOAL: Rgb = [0x17, 0x65, 0x2a];
/// Outlines and dark text.
pub const INK: Rgb = [0x1d, 0x23, 0x30];
/// A box, and the heaviest of several.
pub const BOX: Rgb = [0xa8, 0x7b, 0x45];
/// The heaviest box of several.
pub const HEAVY_BOX: Rgb = [0x5a, 0x3f, 0x1e];
/// The robot's body.
pub const ROBOT: Rgb = [0x34, 0x40, 0x5e];
/// The robot's rim when no accent is given.
pub const ROBOT_RIM: Rgb = [0xff, 0xff, 0xff];
/// The robot's heading.
pub const HEADING: Rgb = [0xff, 0xd3, 0x4d];
/// The robot's path, dashed.
pub const ROBOT_PATH: Rgb = [0x7a, 0x7f, 0x8a];
/// Box paths of other episodes (drawn at `GHOST_ALPHA`).
pub const GHOST: Rgb = [0x1d, 0x23, 0x30];
/// The opacity of those paths.
pub const GHOST_ALPHA: f64 = 0.28;

/// A colour as CSS `#rrggbb`.
pub fn css(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// WCAG relative luminance.
pub fn luminance(c: Rgb) -> f64 {
    let lin = |v: u8| {
        let v = v as f64 / 255.0;
        if v <= 0.03928 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
}

/// WCAG contrast ratio of two colours (1 to 21).
pub fn contrast(a: Rgb, b: Rgb) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_are_the_floors_own() {
        assert_eq!(Band::of(0.3, 0.3, 0.45), Band::Slippery);
        assert_eq!(Band::of(0.45, 0.3, 0.45), Band::Rough);
        assert_eq!(Band::of(0.2, 0.8, 0.2), Band::Slippery);
        assert_eq!(Band::of(0.5, 0.5, 0.5), Band::Even);
    }

    #[test]
    fn paths_stand_out_on_every_band_and_the_bands_apart() {
        let fills = [Band::Slippery.fill(), Band::Rough.fill()];
        for band in [Band::Slippery, Band::Rough] {
            for f in fills {
                assert!(
                    contrast(band.path(), f) >= 3.0,
                    "{band:?} path on {f:?}: {:.2}",
                    contrast(band.path(), f)
                );
            }
        }
        assert!(contrast(Band::Even.path(), Band::Even.fill()) >= 3.0);
        assert!(contrast(fills[0], fills[1]) >= 1.4);
        assert!(contrast(INK, Band::Rough.fill()) >= 4.5 && contrast(GOAL, Band::Rough.fill()) >= 3.0);
        assert_eq!(css(Band::Slippery.path()), "#00665c");
    }
}
