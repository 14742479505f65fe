// Reading a Python state_dict (torch_state_dict.h): the zip through LibTorch's own reader, the
// pickle through a small unpickler of our own that knows the opcodes and globals torch.save uses.
#include "nets/torch_state_dict.h"

#include <caffe2/serialize/inline_container.h>
#include <torch/torch.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "graspkit/core/error.h"

namespace graspkit::nets {
namespace {

// A Python value as far as a state_dict needs one.
struct PyValue;
using PyPtr = std::shared_ptr<PyValue>;
struct PyValue {
  enum class Kind { kNone, kBool, kInt, kFloat, kString, kTuple, kList, kDict, kGlobal, kStorage, kTensor };
  Kind kind = Kind::kNone;
  std::int64_t i = 0;
  double f = 0;
  std::string s;                              // kString; kGlobal: "module.name"
  std::vector<PyPtr> items;                   // kTuple, kList
  std::vector<std::pair<PyPtr, PyPtr>> dict;  // kDict, in insertion order
  torch::Tensor tensor;                       // kStorage (1-D), kTensor
};

PyPtr Make(PyValue::Kind kind) {
  auto v = std::make_shared<PyValue>();
  v->kind = kind;
  return v;
}

const char* KindName(PyValue::Kind k) {
  switch (k) {
    case PyValue::Kind::kNone:
      return "None";
    case PyValue::Kind::kBool:
      return "bool";
    case PyValue::Kind::kInt:
      return "int";
    case PyValue::Kind::kFloat:
      return "float";
    case PyValue::Kind::kString:
      return "str";
    case PyValue::Kind::kTuple:
      return "tuple";
    case PyValue::Kind::kList:
      return "list";
    case PyValue::Kind::kDict:
      return "dict";
    case PyValue::Kind::kGlobal:
      return "class or function";
    case PyValue::Kind::kStorage:
      return "storage";
    case PyValue::Kind::kTensor:
      return "tensor";
  }
  return "?";
}

// "a tensor", "an int".
std::string AKind(PyValue::Kind k) {
  const std::string name = KindName(k);
  return (std::string("aeiou").find(name[0]) != std::string::npos ? "an " : "a ") + name;
}

std::optional<torch::Dtype> StorageDtype(const std::string& global) {
  static const std::map<std::string, torch::Dtype> kTypes{
      {"torch.FloatStorage", torch::kFloat32}, {"torch.DoubleStorage", torch::kFloat64},
      {"torch.HalfStorage", torch::kFloat16},  {"torch.BFloat16Storage", torch::kBFloat16},
      {"torch.LongStorage", torch::kInt64},    {"torch.IntStorage", torch::kInt32},
      {"torch.ShortStorage", torch::kInt16},   {"torch.CharStorage", torch::kInt8},
      {"torch.ByteStorage", torch::kUInt8},    {"torch.BoolStorage", torch::kBool}};
  const auto it = kTypes.find(global);
  if (it == kTypes.end()) return std::nullopt;
  return it->second;
}

class Unpickler {
 public:
  Unpickler(const std::string& bytes, caffe2::serialize::PyTorchStreamReader& zip, const std::string& what)
      : bytes_(bytes), zip_(zip), what_(what) {}

  PyPtr Run() {
    while (true) {
      const std::size_t at = pos_;
      const auto op = static_cast<unsigned char>(Byte());
      switch (op) {
        case 0x80:
          Byte();
          break;  // PROTO
        case 0x95:
          Bytes(8);
          break;  // FRAME
        case '.':
          return Pop("STOP");  // STOP
        case 'c': {            // GLOBAL
          auto g = Make(PyValue::Kind::kGlobal);
          g->s = Line();
          g->s += "." + Line();
          stack_.push_back(g);
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          const PyPtr name = Pop("STACK_GLOBAL"), module = Pop("STACK_GLOBAL");
          auto g = Make(PyValue::Kind::kGlobal);
          g->s = module->s + "." + name->s;
          stack_.push_back(g);
          break;
        }
        case 'q':
          memo_[Uint(1)] = Top();
          break;  // BINPUT
        case 'r':
          memo_[Uint(4)] = Top();
          break;  // LONG_BINPUT
        case 0x94:
          memo_[memo_.size()] = Top();
          break;  // MEMOIZE
        case 'h':
          stack_.push_back(Memo(Uint(1)));
          break;  // BINGET
        case 'j':
          stack_.push_back(Memo(Uint(4)));
          break;  // LONG_BINGET
        case '(':
          marks_.push_back(stack_.size());
          break;  // MARK
        case 't':
          stack_.push_back(Sequence(PyValue::Kind::kTuple, PopMark()));
          break;
        case ')':
          stack_.push_back(Make(PyValue::Kind::kTuple));
          break;
        case 0x85:
        case 0x86:
        case 0x87: {  // TUPLE1..3
          const std::size_t n = op - 0x84;
          if (stack_.size() < n) Fail(at, "TUPLE of an empty stack");
          stack_.push_back(Sequence(PyValue::Kind::kTuple, stack_.size() - n));
          break;
        }
        case ']':
          stack_.push_back(Make(PyValue::Kind::kList));
          break;
        case 'a': {  // APPEND
          const PyPtr v = Pop("APPEND");
          Expect(Top(), PyValue::Kind::kList, at)->items.push_back(v);
          break;
        }
        case 'e': {  // APPENDS
          const std::size_t m = PopMark();
          if (m == 0) Fail(at, "APPENDS without a list");
          const PyPtr list = Expect(stack_[m - 1], PyValue::Kind::kList, at);
          list->items.insert(list->items.end(), stack_.begin() + m, stack_.end());
          stack_.resize(m);
          break;
        }
        case '}':
          stack_.push_back(Make(PyValue::Kind::kDict));
          break;
        case 's': {  // SETITEM
          const PyPtr v = Pop("SETITEM"), k = Pop("SETITEM");
          Expect(Top(), PyValue::Kind::kDict, at)->dict.emplace_back(k, v);
          break;
        }
        case 'u': {  // SETITEMS
          const std::size_t m = PopMark();
          if (m == 0 || (stack_.size() - m) % 2 != 0)
            Fail(at, "SETITEMS without a dict or with an odd count");
          const PyPtr dict = Expect(stack_[m - 1], PyValue::Kind::kDict, at);
          for (std::size_t k = m; k < stack_.size(); k += 2)
            dict->dict.emplace_back(stack_[k], stack_[k + 1]);
          stack_.resize(m);
          break;
        }
        case 'X':
          PushString(Uint(4));
          break;  // BINUNICODE
        case 0x8c:
          PushString(Uint(1));
          break;  // SHORT_BINUNICODE
        case 0x8d:
          PushString(Uint(8));
          break;  // BINUNICODE8
        case 'K':
          PushInt(static_cast<std::int64_t>(Uint(1)));
          break;  // BININT1
        case 'M':
          PushInt(static_cast<std::int64_t>(Uint(2)));
          break;  // BININT2
        case 'J':
          PushInt(static_cast<std::int32_t>(Uint(4)));
          break;      // BININT
        case 0x8a: {  // LONG1: little-endian two's complement
          const std::size_t n = Uint(1);
          if (n > 8) Fail(at, "an integer wider than 64 bits");
          std::uint64_t u = 0;
          const std::string b = Bytes(n);
          for (std::size_t k = 0; k < n; ++k) u |= std::uint64_t(static_cast<unsigned char>(b[k])) << (8 * k);
          if (n > 0 && n < 8 && (static_cast<unsigned char>(b[n - 1]) & 0x80))
            u |= ~std::uint64_t(0) << (8 * n);
          PushInt(static_cast<std::int64_t>(u));
          break;
        }
        case 'G': {  // BINFLOAT: big-endian double
          const std::string b = Bytes(8);
          std::uint64_t u = 0;
          for (char c : b) u = (u << 8) | static_cast<unsigned char>(c);
          auto v = Make(PyValue::Kind::kFloat);
          std::memcpy(&v->f, &u, sizeof u);
          stack_.push_back(v);
          break;
        }
        case 'N':
          stack_.push_back(Make(PyValue::Kind::kNone));
          break;
        case 0x88:
        case 0x89: {  // NEWTRUE, NEWFALSE
          auto v = Make(PyValue::Kind::kBool);
          v->i = op == 0x88;
          stack_.push_back(v);
          break;
        }
        case 'Q':
          stack_.push_back(PersistentLoad(Pop("BINPERSID"), at));
          break;
        case 'R': {  // REDUCE
          const PyPtr args = Expect(Pop("REDUCE"), PyValue::Kind::kTuple, at);
          const PyPtr callable = Expect(Pop("REDUCE"), PyValue::Kind::kGlobal, at);
          stack_.push_back(Reduce(callable->s, args->items, at));
          break;
        }
        case 'b': {  // BUILD: an OrderedDict's state is its _metadata
          Pop("BUILD");
          if (Top()->kind != PyValue::Kind::kDict) Fail(at, "BUILD of " + AKind(Top()->kind));
          break;
        }
        default: {
          std::ostringstream m;
          m << "unsupported pickle opcode 0x" << std::hex << int(op);
          Fail(at, m.str());
        }
      }
    }
  }

 private:
  [[noreturn]] void Fail(std::size_t at, const std::string& message) const {
    throw DataError(what_ + ": corrupt or unsupported data.pkl (" + message + " at byte " +
                    std::to_string(at) + ")");
  }
  char Byte() {
    if (pos_ >= bytes_.size()) Fail(pos_, "truncated");
    return bytes_[pos_++];
  }
  std::string Bytes(std::size_t n) {
    if (n > bytes_.size() - pos_) Fail(pos_, "truncated");
    std::string b = bytes_.substr(pos_, n);
    pos_ += n;
    return b;
  }
  std::uint64_t Uint(std::size_t n) {
    const std::string b = Bytes(n);
    std::uint64_t u = 0;
    for (std::size_t k = 0; k < n; ++k) u |= std::uint64_t(static_cast<unsigned char>(b[k])) << (8 * k);
    return u;
  }
  std::string Line() {
    const std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) Fail(pos_, "truncated");
    std::string s = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  void PushString(std::uint64_t n) {
    auto v = Make(PyValue::Kind::kString);
    v->s = Bytes(n);
    stack_.push_back(v);
  }
  void PushInt(std::int64_t i) {
    auto v = Make(PyValue::Kind::kInt);
    v->i = i;
    stack_.push_back(v);
  }
  PyPtr Top() const {
    if (stack_.empty()) Fail(pos_, "an empty stack");
    return stack_.back();
  }
  PyPtr Pop(const char* op) {
    if (stack_.empty()) Fail(pos_, std::string(op) + " of an empty stack");
    PyPtr v = stack_.back();
    stack_.pop_back();
    return v;
  }
  std::size_t PopMark() {
    if (marks_.empty() || marks_.back() > stack_.size()) Fail(pos_, "no MARK");
    const std::size_t m = marks_.back();
    marks_.pop_back();
    return m;
  }
  PyPtr Memo(std::uint64_t k) const {
    const auto it = memo_.find(k);
    if (it == memo_.end()) Fail(pos_, "a memo entry never stored");
    return it->second;
  }
  PyPtr Expect(const PyPtr& v, PyValue::Kind kind, std::size_t at) const {
    if (v->kind != kind) Fail(at, "expected " + AKind(kind) + ", got " + AKind(v->kind));
    return v;
  }
  // The stack from `from` on, as one tuple or list.
  PyPtr Sequence(PyValue::Kind kind, std::size_t from) {
    auto v = Make(kind);
    v->items.assign(stack_.begin() + from, stack_.end());
    stack_.resize(from);
    return v;
  }

  // ('storage', torch.XStorage, key, location, numel): the zip's record data/<key>.
  PyPtr PersistentLoad(const PyPtr& pid, std::size_t at) {
    const std::vector<PyPtr>& e = Expect(pid, PyValue::Kind::kTuple, at)->items;
    if (e.size() != 5 || e[0]->kind != PyValue::Kind::kString || e[0]->s != "storage" ||
        e[1]->kind != PyValue::Kind::kGlobal || e[2]->kind != PyValue::Kind::kString ||
        e[4]->kind != PyValue::Kind::kInt) {
      Fail(at, "a persistent id that is not a storage");
    }
    const std::optional<torch::Dtype> dtype = StorageDtype(e[1]->s);
    if (!dtype) Fail(at, "storage type " + e[1]->s);
    const std::string& key = e[2]->s;
    auto it = storages_.find(key);
    if (it == storages_.end()) {
      const std::string record = "data/" + key;
      if (!zip_.hasRecord(record)) Fail(at, "no record " + record + " in the zip");
      at::DataPtr data;
      std::size_t size = 0;
      std::tie(data, size) = zip_.getRecord(record);
      const std::int64_t numel = e[4]->i;
      const std::size_t need = static_cast<std::size_t>(numel) * torch::elementSize(*dtype);
      if (numel < 0 || size < need) {
        Fail(at, "record " + record + " holds " + std::to_string(size) + " bytes, " + std::to_string(need) +
                     " expected");
      }
      torch::Tensor t = torch::empty({numel}, torch::TensorOptions().dtype(*dtype));
      if (need > 0) std::memcpy(t.data_ptr(), data.get(), need);
      auto v = Make(PyValue::Kind::kStorage);
      v->tensor = t;
      it = storages_.emplace(key, v).first;
    }
    return it->second;
  }

  std::vector<std::int64_t> Ints(const PyPtr& v, std::size_t at) const {
    std::vector<std::int64_t> out;
    for (const PyPtr& x : Expect(v, PyValue::Kind::kTuple, at)->items) {
      if (x->kind != PyValue::Kind::kInt) Fail(at, "a tensor size or stride that is not an int");
      out.push_back(x->i);
    }
    return out;
  }

  PyPtr Reduce(const std::string& callable, const std::vector<PyPtr>& args, std::size_t at) {
    if (callable == "collections.OrderedDict") {
      if (!args.empty()) Fail(at, "OrderedDict with arguments");
      return Make(PyValue::Kind::kDict);
    }
    if (callable == "torch.jit._pickle.restore_type_tag") {  // torch::pickle_save's typed dict
      if (args.empty()) Fail(at, "restore_type_tag without a value");
      return args[0];
    }
    if (callable == "torch._utils._rebuild_tensor_v2") {
      // (storage, offset, size, stride, requires_grad, backward_hooks[, metadata])
      if (args.size() < 4 || args[0]->kind != PyValue::Kind::kStorage ||
          args[1]->kind != PyValue::Kind::kInt) {
        Fail(at, "_rebuild_tensor_v2 with unexpected arguments");
      }
      const torch::Tensor& storage = args[0]->tensor;
      const std::int64_t offset = args[1]->i;
      const std::vector<std::int64_t> size = Ints(args[2], at), stride = Ints(args[3], at);
      if (size.size() != stride.size()) Fail(at, "a tensor whose size and stride differ in length");
      std::int64_t last = offset;  // the highest element index the view reaches
      bool empty = false;
      for (std::size_t k = 0; k < size.size(); ++k) {
        if (size[k] < 0 || stride[k] < 0) Fail(at, "a negative tensor size or stride");
        if (size[k] == 0) empty = true;
        last += (size[k] - 1) * stride[k];
      }
      if (offset < 0 || (!empty && last >= storage.numel())) Fail(at, "a tensor beyond its storage");
      auto v = Make(PyValue::Kind::kTensor);
      v->tensor = empty ? torch::empty(size, storage.options()) : storage.as_strided(size, stride, offset);
      return v;
    }
    Fail(at, "unsupported object " + callable);
  }

  const std::string& bytes_;
  caffe2::serialize::PyTorchStreamReader& zip_;
  const std::string& what_;
  std::size_t pos_ = 0;
  std::vector<PyPtr> stack_;
  std::vector<std::size_t> marks_;
  std::map<std::uint64_t, PyPtr> memo_;
  std::map<std::string, PyPtr> storages_;
};

std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace

std::vector<NamedTensor> ReadTorchStateDict(const std::string& path, const std::string& what) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(path, ec), what, ": no such file");
  std::unique_ptr<caffe2::serialize::PyTorchStreamReader> zip;
  std::string pickle;
  try {
    zip = std::make_unique<caffe2::serialize::PyTorchStreamReader>(path);
    GRASPKIT_CHECK_DATA(zip->hasRecord("data.pkl"), what, ": no data.pkl in the zip (not a torch.save file)");
    if (zip->hasRecord("byteorder")) {
      at::DataPtr data;
      std::size_t size = 0;
      std::tie(data, size) = zip->getRecord("byteorder");
      const std::string order(static_cast<const char*>(data.get()), size);
      GRASPKIT_CHECK_DATA(order == "little", what, ": byte order \"", order,
                          "\" (only little-endian files are read)");
    }
    at::DataPtr data;
    std::size_t size = 0;
    std::tie(data, size) = zip->getRecord("data.pkl");
    pickle.assign(static_cast<const char*>(data.get()), size);
  } catch (const c10::Error& e) {
    throw DataError(what + ": not a file torch.save writes (" + FirstLine(e.what_without_backtrace()) + ")");
  }
  PyPtr top;
  try {
    top = Unpickler(pickle, *zip, what).Run();
  } catch (const c10::Error& e) {
    throw DataError(what + ": unreadable tensor data (" + FirstLine(e.what_without_backtrace()) + ")");
  }
  GRASPKIT_CHECK_DATA(
      top->kind == PyValue::Kind::kDict, what,
      ": expected a dict of str → tensor (what torch.save(model.state_dict(), F) writes), got ",
      AKind(top->kind));
  std::vector<NamedTensor> out;
  out.reserve(top->dict.size());
  for (const auto& [k, v] : top->dict) {
    GRASPKIT_CHECK_DATA(k->kind == PyValue::Kind::kString, what, ": expected a dict of str → tensor, got ",
                        AKind(k->kind), " key");
    GRASPKIT_CHECK_DATA(v->kind == PyValue::Kind::kTensor, what, ": expected a dict of str → tensor, but ",
                        k->s, " is ", AKind(v->kind));
    out.emplace_back(k->s, v->tensor);
  }
  return out;
}

}  // namespace graspkit::nets
