// The blocked product (the BLIS loop order), written once for a vector type V and included by
// each ISA's translation unit inside its own anonymous namespace, so that nothing compiled with
// that ISA's flags can be merged by the linker with code the baseline build uses.
//
// V provides: `using Reg`, `kWidth` (floats per register), `kColumns` (NR: columns of the
// register tile) and the static functions zero, load (aligned), load_unaligned,
// store_unaligned, broadcast, fma, add, relu and where_positive (the epilogue's, with the
// semantics of GemmEpilogue).
//
//   for each block of KC terms of k:
//     for each row block of MC rows:           pack op(a)[mc x kc] into MR-tall panels
//       for each NR x MR tile: kc fused multiply-adds per register, then c = / += the tile,
//       and on the last block the epilogue (bias, ReLU, mask) before the store
//
// op(b) is read where it is (a tile's NR columns stay in L1 across the row block's tiles); only
// its partial last panel is packed, with zeros. Packing op(b) as well would be repeated by
// every row chunk of a multithreaded product (core/mlp.cpp); in a profile at two threads the
// packing took about a quarter of the kernel's time.
//
// Every element of c is summed over the KC terms of a block from zero and in order, then added
// to c, whatever the block's position in m or n: the result depends on k's blocking alone.

constexpr long kRows = 2 * V::kWidth;   // MR
constexpr long kColumns = V::kColumns;  // NR
constexpr long kDepthBlock = 256;       // KC
constexpr long kRowBlock = 192;         // MC, a multiple of MR for both ISAs
static_assert(kRowBlock % kRows == 0, "row blocks of whole tiles");

inline long min_of(long x, long y) {
  return x < y ? x : y;
}

// Packing buffers of the calling thread, allocated on its first product and kept.
struct PackBuffers {
  float* a = nullptr;
  float* b = nullptr;
  PackBuffers() {
    a = static_cast<float*>(aligned_alloc(64, sizeof(float) * kRowBlock * kDepthBlock));
    b = static_cast<float*>(aligned_alloc(64, sizeof(float) * kDepthBlock * kColumns));
  }
  ~PackBuffers() {
    free(a);
    free(b);
  }
};

PackBuffers& pack_buffers() {
  static thread_local PackBuffers buffers;
  return buffers;
}

// Copies a `count` x `depth` block whose line i starts at lines[i] (terms contiguous) into
// `out` with the terms as rows: out[p * width + i] = lines[i][p], zeros for i >= count. Runs
// over the terms 16 at a time, so the writes stay in a few cache lines while every line is
// read one cache line at a time.
void transpose_lines(const float* const* lines, long count, long width, long depth, float* out) {
  constexpr long kTerms = 16;
  for (long p0 = 0; p0 < depth; p0 += kTerms) {
    const long terms = min_of(kTerms, depth - p0);
    for (long i = 0; i < count; ++i) {
      const float* src = lines[i] + p0;
      for (long p = 0; p < terms; ++p)
        out[(p0 + p) * width + i] = src[p];
    }
    for (long i = count; i < width; ++i) {
      for (long p = 0; p < terms; ++p)
        out[(p0 + p) * width + i] = 0.0f;
    }
  }
}

// Copies a `depth` x `count` block whose term p starts at first + p * stride (the count values
// contiguous) into `out`: out[p * width + i], zeros for i >= count.
void copy_lines(const float* first, long stride, long count, long width, long depth, float* out) {
  for (long p = 0; p < depth; ++p) {
    const float* src = first + p * stride;
    float* dst = out + p * width;
    long i = 0;
    for (; i < count; ++i)
      dst[i] = src[i];
    for (; i < width; ++i)
      dst[i] = 0.0f;
  }
}

// op(a)[row0 : row0 + rows, depth0 : depth0 + depth] into MR-tall panels; each panel holds,
// for every term p, its MR rows contiguously (zeros below the last row)
void pack_a(const GemmOperand<float>& a, long row0, long rows, long depth0, long depth,
            float* out) {
  const float* lines[kRows];
  for (long panel = 0; panel < rows; panel += kRows) {
    const long height = min_of(kRows, rows - panel);
    float* dst = out + panel * depth;
    if (!a.transposed) {  // element (i, p) at data[i + p * stride]: columns are contiguous
      copy_lines(a.data + (row0 + panel) + depth0 * a.stride, a.stride, height, kRows, depth, dst);
    } else {  // element (i, p) at data[p + i * stride]: rows of op(a) are contiguous
      for (long r = 0; r < height; ++r)
        lines[r] = a.data + depth0 + (row0 + panel + r) * a.stride;
      transpose_lines(lines, height, kRows, depth, dst);
    }
  }
}

// op(b)[depth0 : depth0 + depth, column0 : column0 + columns] into NR-wide panels; each panel
// holds, for every term p, its NR columns contiguously (zeros right of the last column)
void pack_b(const GemmOperand<float>& b, long depth0, long depth, long column0, long columns,
            float* out) {
  const float* lines[kColumns];
  for (long panel = 0; panel < columns; panel += kColumns) {
    const long width = min_of(kColumns, columns - panel);
    float* dst = out + panel * depth;
    if (!b.transposed) {  // element (p, j) at data[p + j * stride]
      for (long j = 0; j < width; ++j)
        lines[j] = b.data + depth0 + (column0 + panel + j) * b.stride;
      transpose_lines(lines, width, kColumns, depth, dst);
    } else {  // element (p, j) at data[j + p * stride]
      copy_lines(b.data + (column0 + panel) + depth0 * b.stride, b.stride, width, kColumns, depth,
                 dst);
    }
  }
}

// How a tile reads op(b)(p, j) for its NR columns j: from a packed panel (the last, partial
// panel of a block), or straight from b. Only full panels are read from b, so nothing is read
// past its last column.
struct PackedB {
  const float* data;
  const float* at(long p, long j) const { return data + p * kColumns + j; }
};
struct ColumnMajorB {  // op(b) = b: term p of column j at data[p + j * stride]
  const float* data;
  long stride;
  const float* at(long p, long j) const { return data + p + j * stride; }
};
struct RowMajorB {  // op(b) = b^T: term p of column j at data[j + p * stride]
  const float* data;
  long stride;
  const float* at(long p, long j) const { return data + p * stride + j; }
};

// The epilogue of one tile: pointers at the tile's first row (and column, for the mask); null
// when this depth block is not the last one.
struct TileEpilogue {
  const float* row_bias;
  bool relu;
  const float* mask;
  long mask_stride;
};

// The epilogue on one register of column j (rows r .. r + kWidth of the tile)
inline typename V::Reg finish(typename V::Reg value, const TileEpilogue& epilogue, long r, long j) {
  if (epilogue.row_bias != nullptr)
    value = V::add(value, V::load_unaligned(epilogue.row_bias + r));
  if (epilogue.relu)
    value = V::relu(value);
  if (epilogue.mask != nullptr)
    value =
        V::where_positive(V::load_unaligned(epilogue.mask + r + j * epilogue.mask_stride), value);
  return value;
}

// The same on one element, for edge tiles
inline float finish(float value, const TileEpilogue& epilogue, long i, long j) {
  if (epilogue.row_bias != nullptr)
    value = value + epilogue.row_bias[i];
  if (epilogue.relu)
    value = value < 0.0f ? 0.0f : value;  // NaN kept, as MAXPS(0, x)
  if (epilogue.mask != nullptr && !(epilogue.mask[i + j * epilogue.mask_stride] > 0.0f))
    value = 0.0f;
  return value;
}

// One MR x NR tile: `depth` fused multiply-adds per register from zero, then c = tile (first
// block, no accumulation) or c += tile, then the epilogue when given. Only rows x columns of
// the tile are written. Without `LowerHalf` (a tile of at most kWidth rows: a small layer, or
// the last rows of a large one) only the upper register of each column is computed, at half
// the cost; every element's sum is the same either way.
template <bool LowerHalf, typename B>
void tile(long depth, const float* a_panel, const B& b, float* c, long ldc, long rows, long columns,
          bool add_to_c, const TileEpilogue* epilogue) {
  typename V::Reg upper[kColumns], lower[kColumns];
  for (long j = 0; j < kColumns; ++j) {
    upper[j] = V::zero();
    lower[j] = V::zero();
  }
  for (long p = 0; p < depth; ++p) {
    const typename V::Reg a0 = V::load(a_panel + p * kRows);
    if (LowerHalf) {
      const typename V::Reg a1 = V::load(a_panel + p * kRows + V::kWidth);
      for (long j = 0; j < kColumns; ++j) {
        const typename V::Reg broadcast = V::broadcast(b.at(p, j));
        upper[j] = V::fma(a0, broadcast, upper[j]);
        lower[j] = V::fma(a1, broadcast, lower[j]);
      }
    } else {
      for (long j = 0; j < kColumns; ++j)
        upper[j] = V::fma(a0, V::broadcast(b.at(p, j)), upper[j]);
    }
  }
  if (LowerHalf && rows == kRows && columns == kColumns) {
    for (long j = 0; j < kColumns; ++j) {
      float* column = c + j * ldc;
      typename V::Reg top = upper[j], bottom = lower[j];
      if (add_to_c) {
        top = V::add(V::load_unaligned(column), top);
        bottom = V::add(V::load_unaligned(column + V::kWidth), bottom);
      }
      if (epilogue != nullptr) {
        top = finish(top, *epilogue, 0, j);
        bottom = finish(bottom, *epilogue, V::kWidth, j);
      }
      V::store_unaligned(column, top);
      V::store_unaligned(column + V::kWidth, bottom);
    }
    return;
  }
  // an edge tile: through a buffer, the same operations
  alignas(64) float values[kRows * kColumns];
  for (long j = 0; j < kColumns; ++j) {
    V::store_unaligned(values + j * kRows, upper[j]);
    V::store_unaligned(values + j * kRows + V::kWidth, lower[j]);
  }
  for (long j = 0; j < columns; ++j) {
    float* column = c + j * ldc;
    const float* tile_column = values + j * kRows;
    for (long i = 0; i < rows; ++i) {
      const float value = add_to_c ? column[i] + tile_column[i] : tile_column[i];
      column[i] = epilogue != nullptr ? finish(value, *epilogue, i, j) : value;
    }
  }
}

// The tiles of one packed row block (rows x depth) against all `columns` columns of op(b):
// full panels read b in place, the partial last one from `edge_panel`.
// `epilogue` (null when none) points at the block's first row and column 0.
void row_block_tiles(const float* a_block, long rows, long depth, const GemmOperand<float>& b,
                     long depth0, long columns, const float* edge_panel, float* c, long ldc,
                     bool add_to_c, const TileEpilogue* epilogue) {
  for (long j = 0; j < columns; j += kColumns) {
    const long width = min_of(kColumns, columns - j);
    float* c_panel = c + j * ldc;
    for (long i = 0; i < rows; i += kRows) {
      const long height = min_of(kRows, rows - i);
      const float* a_panel = a_block + i * depth;
      TileEpilogue at_tile;
      if (epilogue != nullptr) {
        at_tile = *epilogue;
        if (at_tile.row_bias != nullptr)
          at_tile.row_bias += i;
        if (at_tile.mask != nullptr)
          at_tile.mask += i + j * at_tile.mask_stride;
      }
      const TileEpilogue* tile_epilogue = epilogue != nullptr ? &at_tile : nullptr;
      const auto run = [&](const auto& b_reader) {
        if (height > V::kWidth)
          tile<true>(depth, a_panel, b_reader, c_panel + i, ldc, height, width, add_to_c,
                     tile_epilogue);
        else
          tile<false>(depth, a_panel, b_reader, c_panel + i, ldc, height, width, add_to_c,
                      tile_epilogue);
      };
      if (width < kColumns)
        run(PackedB{edge_panel});
      else if (!b.transposed)
        run(ColumnMajorB{b.data + depth0 + j * b.stride, b.stride});
      else
        run(RowMajorB{b.data + j + depth0 * b.stride, b.stride});
    }
  }
}

void blocked_gemm(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
                  float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue) {
  PackBuffers& buffers = pack_buffers();
  const long full_columns = n / kColumns * kColumns;
  const bool has_epilogue =
      epilogue.row_bias != nullptr || epilogue.relu || epilogue.mask != nullptr;
  for (long depth0 = 0; depth0 < k; depth0 += kDepthBlock) {
    const long depth = min_of(kDepthBlock, k - depth0);
    const bool add_to_c = accumulate || depth0 > 0;
    const bool last_block = depth0 + depth >= k;
    // op(b) is read in place, but for its partial last panel
    if (full_columns < n)
      pack_b(b, depth0, depth, full_columns, n - full_columns, buffers.b);
    for (long row0 = 0; row0 < m; row0 += kRowBlock) {
      const long rows = min_of(kRowBlock, m - row0);
      pack_a(a, row0, rows, depth0, depth, buffers.a);
      TileEpilogue block_epilogue{
          epilogue.row_bias != nullptr ? epilogue.row_bias + row0 : nullptr, epilogue.relu,
          epilogue.mask != nullptr ? epilogue.mask + row0 : nullptr, epilogue.mask_stride};
      row_block_tiles(buffers.a, rows, depth, b, depth0, n, buffers.b, c + row0, ldc, add_to_c,
                      has_epilogue && last_block ? &block_epilogue : nullptr);
    }
  }
}
