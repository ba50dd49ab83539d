//! Mesh topology: welding duplicate vertices, consistent winding, boundary and non-manifold
//! edges, and edge-connected bodies.

use std::collections::HashMap;

/// Scales to metres, merges bit-identical vertices and drops unused ones.
pub(super) fn weld(positions: &[[f64; 3]], triangles: &[[u32; 3]], scale: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(positions.len());
    let mut remap = vec![u32::MAX; positions.len()];
    let mut vertices = Vec::with_capacity(positions.len());
    let mut out = Vec::with_capacity(triangles.len());
    for tri in triangles {
        let t = tri.map(|i| {
            let i = i as usize;
            if remap[i] == u32::MAX {
                // `+ 0.0` turns −0 into +0 so the two weld.
                let key = positions[i].map(|c| (c + 0.0).to_bits());
                remap[i] = *index.entry(key).or_insert_with(|| {
                    vertices.push(std::array::from_fn(|k| positions[i][k] * scale[k]));
                    (vertices.len() - 1) as u32
                });
            }
            remap[i]
        });
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            out.push(t);
        } else {
            out.push([t[0], t[0], t[0]]); // dropped as zero-area, and counted
        }
    }
    (vertices, out)
}

/// Edge statistics and the winding fixes made.
pub(super) struct Topology {
    pub(super) boundary: usize,
    pub(super) nonmanifold: usize,
    pub(super) rewound: usize,
    pub(super) conflicts: usize,
}

/// Makes the winding of each edge-connected patch consistent (keeping the majority's
/// orientation), and counts boundary and non-manifold edges.
pub(super) fn orient(triangles: &mut [[u32; 3]]) -> Topology {
    // Every face edge as (undirected key, face * 3 + edge, runs from low to high index), sorted so
    // that the uses of an edge are adjacent: no hashing, 16 bytes per face edge.
    let mut uses: Vec<(u64, u32, bool)> = Vec::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            uses.push(((u64::from(a.min(b)) << 32) | u64::from(a.max(b)), (t * 3 + k) as u32, a < b));
        }
    }
    uses.sort_unstable();
    // The face across each face edge (if exactly two faces share it) and its direction there.
    let mut across = vec![(u32::MAX, false); uses.len()];
    let (mut boundary, mut nonmanifold) = (0, 0);
    for group in uses.chunk_by(|x, y| x.0 == y.0) {
        match group {
            [_] => boundary += 1,
            [x, y] => {
                across[x.1 as usize] = (y.1 / 3, y.2);
                across[y.1 as usize] = (x.1 / 3, x.2);
            }
            _ => nonmanifold += 1,
        }
    }
    drop(uses);
    let mut flip = vec![false; triangles.len()];
    let mut seen = vec![false; triangles.len()];
    let (mut rewound, mut conflicts) = (0, 0);
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..triangles.len() {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        queue.push_back(seed);
        let mut patch = Vec::new();
        while let Some(t) = queue.pop_front() {
            patch.push(t);
            let tri = triangles[t];
            for k in 0..3 {
                let (u, fwd) = across[t * 3 + k];
                if u == u32::MAX {
                    continue;
                }
                // This face's current direction along the edge; the neighbour must run it the other way.
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let here = (a < b) != flip[t];
                let u = u as usize;
                let want_flip = fwd == here;
                if !seen[u] {
                    seen[u] = true;
                    flip[u] = want_flip;
                    queue.push_back(u);
                } else if flip[u] != want_flip {
                    conflicts += 1;
                }
            }
        }
        let flipped = patch.iter().filter(|&&t| flip[t]).count();
        let keep_seed = flipped * 2 <= patch.len();
        for &t in &patch {
            let f = flip[t] == keep_seed;
            if f {
                triangles[t].swap(1, 2);
                rewound += 1;
            }
        }
    }
    Topology { boundary, nonmanifold, rewound, conflicts: conflicts / 2 }
}

/// How many edge-connected bodies, and how far apart the two largest are.
pub(super) struct Bodies {
    pub(super) count: usize,
    pub(super) gap: String,
}

pub(super) fn bodies(v: &[[f64; 3]], triangles: &[[u32; 3]]) -> Bodies {
    let mut parent: Vec<u32> = (0..v.len() as u32).collect();
    fn find(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            p[i as usize] = p[p[i as usize] as usize];
            i = p[i as usize];
        }
        i
    }
    for t in triangles {
        for k in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut groups: HashMap<u32, (usize, [f64; 3], [f64; 3])> = HashMap::new();
    for t in triangles {
        let root = find(&mut parent, t[0]);
        let g = groups.entry(root).or_insert((0, [f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
        g.0 += 1;
        for &i in t {
            for (k, &c) in v[i as usize].iter().enumerate() {
                g.1[k] = g.1[k].min(c);
                g.2[k] = g.2[k].max(c);
            }
        }
    }
    let mut list: Vec<_> = groups.into_values().collect();
    list.sort_by(|a, b| b.0.cmp(&a.0).then(a.1[0].total_cmp(&b.1[0])));
    let gap = match list.as_slice() {
        [a, b, ..] => {
            let d = (0..3).map(|k| (a.1[k] - b.2[k]).max(b.1[k] - a.2[k]).max(0.0)).map(|d| d * d).sum::<f64>().sqrt();
            if d > 0.0 {
                format!("the two largest are {:.1} mm apart", d * 1000.0)
            } else {
                "the two largest overlap: intersecting shells?".into()
            }
        }
        _ => String::new(),
    };
    Bodies { count: list.len(), gap }
}
