#pragma once
/// @file
/// Reading a `state_dict` that Python's `torch.save(model.state_dict(), FILE)` wrote: the zip
/// format (PyTorch ≥ 1.6) whose `data.pkl` is a protocol-2 pickle of a `collections.OrderedDict`
/// of str → tensor, each tensor's storage a `data/<key>` record of the zip.
///
/// Why not `torch::pickle_load`: LibTorch 1.13 (Debian's) turns every `collections.OrderedDict`
/// into None, so a Python state_dict fails with "Expected GenericDict but got None"
/// (pytorch/pytorch#100741). This reader takes the few opcodes and globals such a file
/// uses, and also reads what `torch::pickle_save` writes (a dict wrapped in
/// `torch.jit._pickle.restore_type_tag`).

#include <torch/types.h>

#include <string>
#include <utility>
#include <vector>

namespace graspkit::nets {

/// One named tensor of a state_dict, in the file's order.
using NamedTensor = std::pair<std::string, torch::Tensor>;

/// The str → tensor dict stored at `path`, in the file's order; each tensor on the CPU, of the
/// file's dtype, owning its memory (a view of a shared storage stays a view of that storage).
/// @throws DataError "<what>: ..." when the file is missing or unreadable, not a zip that
///   torch.save writes, its pickle is corrupt or uses what a state_dict does not, or its object is
///   not a dict of str → tensor.
std::vector<NamedTensor> ReadTorchStateDict(const std::string& path, const std::string& what);

}  // namespace graspkit::nets
