// A folder of balanced mass splits (integrate/mass_split_bound.h), the dt bound's set-up, shared by
// runs: the runs of one mesh (the velocities of a Table 2 row) balance it once. The balancing is
// most of a run's set-up (12 rounds of an eigenvalue per tet) and depends on the mesh and the
// material alone, so a stored split gives the run the bound, and so the dt, it would have
// computed, bit for bit.
//
// An entry is named by the SHA-256 of everything the balancing reads: the engine's version and
// the balancing's revision (MassSplitBound::kRevision), the rounds, the material's lambda and mu,
// and the bytes of the model's tets, gradients and masses. It holds that digest again, the split
// and a CRC-32 of all of it, and the run proves what it loads a bound of its model (each node's
// shares within its mass, omega_max the split's exact evaluation). A run that finds an entry
// damaged, of another model or not a bound computes the split afresh and replaces the entry.
// Entries are written through a temporary file named by host and process (write_file_atomically),
// so runs of one mesh that start together, here or on machines sharing the folder, each write a
// whole entry, and readers see a whole one or none. A writer killed mid-write leaves its temporary
// (16 bytes a tet); each store removes those of this host whose process is gone, and any older than
// a day (a write takes seconds). The entries only grow; deleting the folder, or any entry, at any
// time costs the next runs of those meshes their balancing, nothing else.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "integrate/mass_split_bound.h"
#include "model/model.h"
#include "pdsfem/status.h"

namespace pdsfem::io {

// The entry's name: the hex SHA-256 of what MassSplitBound::balanced(m, iterations) reads; empty
// if OpenSSL fails.
std::string mass_split_key(const model::Model& m, int iterations);

// The stored bound of `key` for a model of `tets` tets: nullopt without an entry; `rejected` says
// why an entry was found and not used (damaged, another key or size), and is empty otherwise.
std::optional<integrate::MassSplitBound> load_mass_split(const std::string& dir, const std::string& key,
                                                         std::int64_t tets, std::string* rejected);
// Stores the entry (removing stale temporaries first, prune_stale_temporaries).
Status store_mass_split(const std::string& dir, const std::string& key, const integrate::MassSplitBound& bound);

// Removes DIR's entry temporaries (`mass-split-KEY.bin.tmp.HOST.PID`) that no writer can finish:
// this host's whose process is gone, and anyone's older than `max_age_seconds`. Returns how many.
int prune_stale_temporaries(const std::string& dir, double max_age_seconds = 86400);
std::string mass_split_path(const std::string& dir, const std::string& key);

}  // namespace pdsfem::io
