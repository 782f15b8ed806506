//! Packing network inputs: rows of several blocks side by side (`[o_n, g_n]`,
//! `[u/max_u, o_n, g_n]`), as every agent's heads take them.

/// Packs row-wise `[a_i, b_i, …]` from blocks of the given widths.
pub fn pack_rows(blocks: &[(&[f32], usize)], rows: usize) -> Vec<f32> {
    let mut out = Vec::new();
    pack_rows_into(&mut out, blocks, rows);
    out
}

/// [`pack_rows`] into `out`, reusing its allocation.
pub fn pack_rows_into(out: &mut Vec<f32>, blocks: &[(&[f32], usize)], rows: usize) {
    out.clear();
    for r in 0..rows {
        for &(data, w) in blocks {
            out.extend_from_slice(&data[r * w..(r + 1) * w]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_interleave_their_blocks() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [9.0, 8.0];
        assert_eq!(
            pack_rows(&[(&a, 2), (&b, 1)], 2),
            vec![1.0, 2.0, 9.0, 3.0, 4.0, 8.0]
        );
        let mut out = vec![7.0; 10];
        pack_rows_into(&mut out, &[(&b, 1), (&a, 2)], 1);
        assert_eq!(out, vec![9.0, 1.0, 2.0]);
    }
}
