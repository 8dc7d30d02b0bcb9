//! VTK XML PolyData (`.vtp`) and ParaView collections (`.pvd`): a small writer of the
//! parts a particle snapshot needs (points, one vertex cell per point, point data, field
//! data), after the format's specification ("VTK File Formats", VTK User's Guide).
//!
//! Encoding: every array is `format="binary"`, inline: base64 of a `UInt64` byte count
//! followed by the raw little-endian values, uncompressed (`header_type="UInt64"`). The
//! values are the exact f64 bits (nothing lost to decimal text), the file is well-formed
//! XML that any XML parser reads (raw appended data is not), and it costs a third more
//! than raw bytes; zlib would save little on full-precision floats and cost time.

use base64::Engine;

/// The values of one array, in the VTK type they are written as.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Float64(Vec<f64>),
    UInt32(Vec<u32>),
    UInt8(Vec<u8>),
    Int32(Vec<i32>),
}

impl Values {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::Float64(_) => "Float64",
            Values::UInt32(_) => "UInt32",
            Values::UInt8(_) => "UInt8",
            Values::Int32(_) => "Int32",
        }
    }

    fn len(&self) -> usize {
        match self {
            Values::Float64(v) => v.len(),
            Values::UInt32(v) => v.len(),
            Values::UInt8(v) => v.len(),
            Values::Int32(v) => v.len(),
        }
    }

    /// The raw little-endian bytes.
    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::Float64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::UInt32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::UInt8(v) => v.clone(),
            Values::Int32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// One named array of `components` values per tuple (3 for a vector).
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    pub name: String,
    pub components: usize,
    pub values: Values,
}

impl DataArray {
    pub fn new(name: &str, components: usize, values: Values) -> Self {
        Self {
            name: name.to_string(),
            components,
            values,
        }
    }

    /// Tuples in the array.
    pub fn tuples(&self) -> usize {
        self.values.len() / self.components.max(1)
    }
}

/// A point cloud: `points` interleaved x, y, z; one vertex cell per point, so every
/// ParaView representation shows them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyData {
    pub points: Vec<f64>,
    /// One tuple per point each.
    pub point_data: Vec<DataArray>,
    /// Whole-dataset values (the box, the time), any number of tuples each.
    pub field_data: Vec<DataArray>,
}

/// `s` safe inside an XML attribute.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One `<DataArray>` element, its values inline in base64 after a UInt64 byte count.
fn data_array(out: &mut String, a: &DataArray, indent: &str, tuples_attr: bool) {
    let raw = a.values.bytes();
    let mut block = Vec::with_capacity(8 + raw.len());
    block.extend_from_slice(&(raw.len() as u64).to_le_bytes());
    block.extend_from_slice(&raw);
    out.push_str(&format!(
        "{indent}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{} format=\"binary\">",
        a.values.vtk_type(),
        escape(&a.name),
        a.components,
        if tuples_attr {
            format!(" NumberOfTuples=\"{}\"", a.tuples())
        } else {
            String::new()
        }
    ));
    base64::engine::general_purpose::STANDARD.encode_string(&block, out);
    out.push_str("</DataArray>\n");
}

impl PolyData {
    /// Points in the data set.
    pub fn len(&self) -> usize {
        self.points.len() / 3
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The `.vtp` file. Panics if an array of point data has not one tuple per point
    /// (a programming error: the arrays come from one particle store).
    pub fn to_vtp(&self) -> String {
        let n = self.len();
        for a in &self.point_data {
            assert_eq!(a.tuples(), n, "point data `{}` per point", a.name);
        }
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
        );
        if !self.field_data.is_empty() {
            s.push_str("<FieldData>\n");
            for a in &self.field_data {
                data_array(&mut s, a, "  ", true);
            }
            s.push_str("</FieldData>\n");
        }
        s.push_str(&format!(
            "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<PointData>\n"
        ));
        for a in &self.point_data {
            data_array(&mut s, a, "  ", false);
        }
        s.push_str("</PointData>\n<Points>\n");
        let points = DataArray::new("Points", 3, Values::Float64(self.points.clone()));
        data_array(&mut s, &points, "  ", false);
        s.push_str("</Points>\n<Verts>\n");
        let count = i32::try_from(n).expect("fewer than 2^31 particles");
        let connectivity = DataArray::new("connectivity", 1, Values::Int32((0..count).collect()));
        let offsets = DataArray::new("offsets", 1, Values::Int32((1..=count).collect()));
        data_array(&mut s, &connectivity, "  ", false);
        data_array(&mut s, &offsets, "  ", false);
        s.push_str("</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
        s
    }
}

/// A ParaView collection (`.pvd`): one `<DataSet>` per (time, file), the files' paths
/// relative to the collection, so ParaView opens the series as one data set in time.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        // `{:e}` is the shortest text that reads back to the same f64.
        s.push_str(&format!(
            "  <DataSet timestep=\"{t:e}\" part=\"0\" file=\"{}\"/>\n",
            escape(file)
        ));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_array_is_a_byte_count_then_its_values_in_base64() {
        let mut s = String::new();
        let a = DataArray::new("kind", 1, Values::UInt8(vec![0, 1, 2]));
        data_array(&mut s, &a, "", false);
        // 03 00 00 00 00 00 00 00 | 00 01 02
        let block = [3u8, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2];
        let b64 = base64::engine::general_purpose::STANDARD.encode(block);
        assert_eq!(
            s,
            format!(
                "<DataArray type=\"UInt8\" Name=\"kind\" NumberOfComponents=\"1\" \
                 format=\"binary\">{b64}</DataArray>\n"
            )
        );
    }

    #[test]
    fn a_collection_lists_its_files_with_times_that_read_back() {
        let s = pvd(&[(0.0, "a.vtp".into()), (1.0 / 3.0, "b&c.vtp".into())]);
        assert!(
            s.contains("timestep=\"0e0\" part=\"0\" file=\"a.vtp\""),
            "{s}"
        );
        assert!(s.contains("file=\"b&amp;c.vtp\""), "{s}");
        let t: f64 = s
            .split("timestep=\"")
            .nth(2)
            .and_then(|r| r.split('"').next())
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(t.to_bits(), (1.0f64 / 3.0).to_bits());
    }
}
