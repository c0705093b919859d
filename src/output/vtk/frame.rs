//! What every VTK file of a run says about the moment it shows, as VTK FieldData: the step, the simulated
//! time, the suction, the stage and the axial strain, so that a ParaView annotation or a script reading one
//! file alone knows where in the run it lies.

use super::xml::Array;
use crate::scenario::StageKind;
use crate::snapshot::Snapshot;

/// Field-data array names of every run .vtp, in file order.
pub const FIELD_ARRAYS: [&str; 7] = [
    "step",
    "time",
    "TimeValue",
    "suction",
    "stage",
    "stage_kind",
    "axial_strain",
];

/// The moment a frame shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameInfo {
    /// DEM step.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Matric suction (Pa).
    pub suction: f64,
    /// Index of the stage in the scenario's `stages` (from 0) and its kind; None outside a run.
    pub stage: Option<(usize, StageKind)>,
    /// Axial strain of a triaxial shear (compression positive); None outside a shear.
    pub axial_strain: Option<f64>,
}

impl FrameInfo {
    /// The moment of `snap`, outside any stage.
    pub fn of_snapshot(snap: &Snapshot) -> Self {
        Self {
            step: snap.step,
            time: snap.time,
            suction: snap.suction,
            stage: None,
            axial_strain: None,
        }
    }

    /// The field data: `stage` is −1 and `stage_kind` "none" outside a run, `axial_strain` NaN outside a
    /// shear (VTK has no missing value; NaN is what ParaView shows as such). `TimeValue` repeats `time`
    /// under the name VTK's readers take as the dataset's time when the file is opened without its .pvd.
    pub fn field_data(&self) -> Vec<Array> {
        let (stage, kind) = match self.stage {
            Some((k, kind)) => (k as i64, kind.as_str()),
            None => (-1, "none"),
        };
        vec![
            Array::scalars_i64("step", vec![self.step as i64]),
            Array::scalars_f64("time", vec![self.time]),
            Array::scalars_f64("TimeValue", vec![self.time]),
            Array::scalars_f64("suction", vec![self.suction]),
            Array::scalars_i64("stage", vec![stage]),
            Array::strings("stage_kind", vec![kind.to_string()]),
            Array::scalars_f64("axial_strain", vec![self.axial_strain.unwrap_or(f64::NAN)]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::vtk::PolyData;

    #[test]
    fn field_data_precedes_the_piece_with_its_tuple_counts() {
        let info = FrameInfo {
            step: 7,
            time: 1e-3,
            suction: 2e4,
            stage: Some((1, StageKind::Triaxial)),
            axial_strain: Some(0.01),
        };
        let pd = PolyData {
            field_data: info.field_data(),
            ..Default::default()
        };
        let xml = pd.to_xml();
        let (field, piece) = (
            xml.find("<FieldData>").unwrap(),
            xml.find("<Piece").unwrap(),
        );
        assert!(field < piece);
        for name in FIELD_ARRAYS {
            assert!(xml.contains(&format!("Name=\"{name}\"")), "{name}");
        }
        assert!(xml.contains(
            "type=\"String\" Name=\"stage_kind\" NumberOfComponents=\"1\" NumberOfTuples=\"1\""
        ));
        let names: Vec<String> = info.field_data().into_iter().map(|a| a.name).collect();
        assert_eq!(names, FIELD_ARRAYS);
    }
}
