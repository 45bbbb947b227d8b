//! Accessor checks: every accessor's type and shape, and its bytes inside its buffer view and
//! buffer (sparse ones too), before the gltf crate's readers touch it (they would panic on a
//! wrong shape or read out of range).

use gltf::accessor::{DataType, Dimensions};

use crate::error::Result;

use super::Loader;

impl Loader<'_> {
    /// Checks that `accessor` has the expected type and lies inside its buffer view and buffer;
    /// a sparse accessor (glTF 2.0 §3.6.2.3) also needs its indices and values in range and its
    /// indices strictly increasing and below its count (the reader would silently skip others).
    pub(super) fn check_accessor(
        &self,
        accessor: &gltf::Accessor,
        what: &str,
        types: &[DataType],
        dimensions: Dimensions,
    ) -> Result<()> {
        let index = accessor.index();
        if accessor.dimensions() != dimensions || !types.contains(&accessor.data_type()) {
            return Err(self.error(format!(
                "accessor {index} ({what}) is {:?} {:?}; expected {dimensions:?} of {types:?}",
                accessor.dimensions(),
                accessor.data_type()
            )));
        }
        if let Some(sparse) = accessor.sparse() {
            return self.check_sparse(accessor, &sparse, what);
        }
        let view = accessor
            .view()
            .ok_or_else(|| self.error(format!("accessor {index} ({what}) has no buffer view")))?;
        let (offset, count, element) = (accessor.offset(), accessor.count(), accessor.size());
        self.check_range(
            &view,
            offset,
            count,
            element,
            &format!("accessor {index} ({what})"),
        )
    }

    /// Checks that `count` elements of `element` bytes from `offset` lie inside `view`, and
    /// `view` inside its buffer.
    fn check_range(
        &self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        element: usize,
        what: &str,
    ) -> Result<()> {
        let stride = view.stride().unwrap_or(element);
        let needed = match count {
            0 => 0,
            count => offset + stride * (count - 1) + element,
        };
        if needed > view.length() {
            return Err(self.error(format!(
                "{what} is out of range: it needs {needed} bytes of buffer view {}, which has {}",
                view.index(),
                view.length()
            )));
        }
        let buffer_length = self.buffers[view.buffer().index()].len();
        if view.offset() + view.length() > buffer_length {
            return Err(self.error(format!(
                "buffer view {} ends at byte {}, past the end of buffer {} ({buffer_length} bytes)",
                view.index(),
                view.offset() + view.length(),
                view.buffer().index()
            )));
        }
        Ok(())
    }

    /// A sparse accessor: its base view (optional: zeros without one), its indices and values in
    /// range, its indices strictly increasing and below its count.
    fn check_sparse(
        &self,
        accessor: &gltf::Accessor,
        sparse: &gltf::accessor::sparse::Sparse,
        what: &str,
    ) -> Result<()> {
        let index = accessor.index();
        let name = format!("accessor {index} ({what})");
        let (count, element) = (accessor.count(), accessor.size());
        if let Some(view) = accessor.view() {
            self.check_range(&view, accessor.offset(), count, element, &name)?;
        }
        let (indices, values) = (sparse.indices(), sparse.values());
        let index_size = indices.index_type().size();
        let (indices_view, values_view) = (indices.view(), values.view());
        let what_indices = format!("{name}'s sparse indices");
        self.check_range(
            &indices_view,
            indices.offset(),
            sparse.count(),
            index_size,
            &what_indices,
        )?;
        let what_values = format!("{name}'s sparse values");
        self.check_range(
            &values_view,
            values.offset(),
            sparse.count(),
            element,
            &what_values,
        )?;
        let data = &self.buffers[indices_view.buffer().index()];
        let start = indices_view.offset() + indices.offset();
        let mut previous: Option<usize> = None;
        for k in 0..sparse.count() {
            let at = start + k * index_size;
            let value = match index_size {
                1 => usize::from(data[at]),
                2 => usize::from(u16::from_le_bytes([data[at], data[at + 1]])),
                _ => u32::from_le_bytes(data[at..at + 4].try_into().unwrap()) as usize,
            };
            if value >= count || previous.is_some_and(|p| value <= p) {
                return Err(self.error(format!(
                    "{name}: sparse index {k} is {value}; sparse indices must increase strictly \
                     and stay below the accessor's count {count}"
                )));
            }
            previous = Some(value);
        }
        Ok(())
    }
}
