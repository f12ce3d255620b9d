//! Counterbalanced orders: a balanced Latin square (Williams 1949). Every condition appears
//! once at every position, and follows every other condition equally often, so order and
//! first-order carry-over effects are balanced across each full set of rows.

/// The rows of a Williams design for `n` conditions, as condition indices: `n` rows for even
/// `n`, `2n` (the square and its mirror) for odd `n`.
pub fn williams_square(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return Vec::new();
    }
    // First row 0, 1, n−1, 2, n−2, …; row r adds r (mod n).
    let mut first = vec![0];
    let (mut low, mut high) = (1usize, n - 1);
    for i in 1..n {
        if i % 2 == 1 {
            first.push(low);
            low += 1;
        } else {
            first.push(high);
            high -= 1;
        }
    }
    let mut rows: Vec<Vec<usize>> = (0..n)
        .map(|r| first.iter().map(|c| (c + r) % n).collect())
        .collect();
    if n % 2 == 1 {
        let mirrored: Vec<Vec<usize>> = rows
            .iter()
            .map(|row| row.iter().rev().copied().collect())
            .collect();
        rows.extend(mirrored);
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every condition once per row and per position; every ordered pair (a then b) equally often.
    fn assert_balanced(n: usize) {
        let rows = williams_square(n);
        assert_eq!(rows.len(), if n.is_multiple_of(2) { n } else { 2 * n });
        let mut follows = vec![vec![0usize; n]; n];
        for row in &rows {
            let mut sorted = row.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "n {n}: row {row:?}");
            for w in row.windows(2) {
                follows[w[0]][w[1]] += 1;
            }
        }
        for pos in 0..n {
            let mut col: Vec<usize> = rows.iter().map(|r| r[pos]).collect();
            col.sort_unstable();
            col.dedup();
            assert_eq!(col.len(), n, "n {n}: position {pos}");
        }
        let expected = if n.is_multiple_of(2) { 1 } else { 2 };
        for (a, row) in follows.iter().enumerate() {
            for (b, &count) in row.iter().enumerate() {
                if a != b {
                    assert_eq!(count, expected, "n {n}: {a} then {b}");
                }
            }
        }
    }

    #[test]
    fn williams_squares_are_balanced_for_even_and_odd_sizes() {
        for n in 2..=9 {
            assert_balanced(n);
        }
    }

    #[test]
    fn four_conditions_give_the_textbook_square() {
        assert_eq!(
            williams_square(4),
            vec![
                vec![0, 1, 3, 2],
                vec![1, 2, 0, 3],
                vec![2, 3, 1, 0],
                vec![3, 0, 2, 1]
            ]
        );
    }

    #[test]
    fn a_plain_cyclic_square_would_fail_the_balance_check() {
        // The check itself can fail: a cyclic Latin square has each condition at each position
        // but 0 is always followed by 1.
        let cyclic: Vec<Vec<usize>> = (0..4)
            .map(|r| (0..4).map(|c| (c + r) % 4).collect())
            .collect();
        let zero_then_one = cyclic
            .iter()
            .filter(|r| r.windows(2).any(|w| w == [0, 1]))
            .count();
        assert_eq!(zero_then_one, 3);
    }
}
