//! What an agent back-end's world looks like, for pictures of a run (`swarm replay`): the
//! arena, its walls, the option sites as declared, and the size of a robot's body. A
//! back-end gives it through [`super::BackendPlan::scene`]; `world.json` records it.

use super::sites::SiteSpec;

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Arena width and height, m.
    pub width: f64,
    pub height: f64,
    /// Periodic boundaries (points back-end `torus`).
    pub torus: bool,
    /// A robot's body radius, m (0 for point agents: drawn at a fixed size).
    pub body_radius: f64,
    /// Straight walls inside the arena: (from, to), m.
    pub walls: Vec<((f64, f64), (f64, f64))>,
    /// The sites as declared (a site placed at random or rotated per run is drawn where
    /// it is declared, flagged by `random`).
    pub sites: Vec<SiteSpec>,
    /// The fields a tracked run records (kilobot `field` entries), as their coarse grids.
    pub fields: Vec<FieldGrid>,
}

/// The coarse grid a tracked field is recorded on: `columns` x `rows` cells of
/// `cell_width` x `cell_height` m from the arena's south-west corner (the last ones may
/// reach past the arena, as the field's own cells do).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldGrid {
    pub name: String,
    pub columns: usize,
    pub rows: usize,
    pub cell_width: f64,
    pub cell_height: f64,
}

impl Scene {
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::json;
        let sites: Vec<_> = self
            .sites
            .iter()
            .map(|s| {
                json!({
                    "name": s.name, "index": s.index, "x": s.x, "y": s.y, "random": s.random,
                    "radius": s.radius, "half": s.half.map(|(w, h)| vec![w, h]), "quality": s.quality,
                })
            })
            .collect();
        let walls: Vec<_> = self
            .walls
            .iter()
            .map(|(a, b)| json!([a.0, a.1, b.0, b.1]))
            .collect();
        let fields: Vec<_> = self
            .fields
            .iter()
            .map(|f| {
                json!({
                    "name": f.name, "columns": f.columns, "rows": f.rows,
                    "cell_width": f.cell_width, "cell_height": f.cell_height,
                })
            })
            .collect();
        json!({
            "width": self.width, "height": self.height, "torus": self.torus,
            "body_radius": self.body_radius, "walls": walls, "sites": sites, "fields": fields,
        })
    }
}
