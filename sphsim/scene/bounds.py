"""Bounded input: YAML that cannot blow up memory or time, and error messages of bounded length.

PyYAML's safe_load still expands aliases into shared objects, so a 300-character "billion
laughs" document is a few hundred nodes to parse but 10^9 to walk (deepcopy, repr, flatten):
the expanded size is counted on the composed node graph, before anything is constructed. Deep
nesting is refused before PyYAML's recursive composer reaches Python's recursion limit, and a
file is refused by its size before it is read.
"""
import yaml

# A scene or sweep file is a few hundred nodes; these leave two orders of magnitude of room.
MAX_FILE_BYTES = 1 << 20          # 1 MiB
MAX_NODES = 100_000               # expanded nodes (aliases counted at every use)
MAX_DEPTH = 64                    # nested sequences/mappings
VALUE_CHARS = 60                  # how much of a bad value an error message repeats
MAX_SNAPSHOTS = 100_000           # snapshots one run may write (t_end / output.every)


class InputTooLarge(ValueError):
    """YAML beyond the bounds above; the message says which bound."""


def short(value, limit=VALUE_CHARS):
    """repr(value) cut to `limit` characters, without building the whole repr of a huge value
    (aliased lists share their items, so a full repr can be gigabytes)."""
    parts, budget = [], [limit + 1]

    def emit(text):
        parts.append(text[:budget[0]])
        budget[0] -= len(parts[-1])

    def walk(v):
        if budget[0] <= 0:
            return
        if isinstance(v, (list, tuple, dict)):
            emit("{" if isinstance(v, dict) else "[")
            for i, item in enumerate(v.items() if isinstance(v, dict) else v):
                if budget[0] <= 0:
                    return
                if i:
                    emit(", ")
                if isinstance(v, dict):
                    walk(item[0])
                    emit(": ")
                    item = item[1]
                walk(item)
            emit("}" if isinstance(v, dict) else "]")
        else:
            emit(repr(v))

    walk(value)
    text = "".join(parts)
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses deep nesting while composing, and aliases where they are not allowed."""

    allow_aliases = True

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent) and not self.allow_aliases:
            raise InputTooLarge("YAML aliases (*name) are not allowed here")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise InputTooLarge(f"nested more than {MAX_DEPTH} levels deep")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _NoAliasLoader(_BoundedLoader):
    allow_aliases = False


def expanded_size(node, limit=MAX_NODES):
    """Nodes in the document once every alias is expanded, counted on the shared graph (so in
    time linear in the text); raises InputTooLarge past `limit`."""
    sizes = {}

    def size(n):
        if id(n) in sizes:
            return sizes[id(n)]
        if isinstance(n, yaml.SequenceNode):
            total = 1 + sum(size(c) for c in n.value)
        elif isinstance(n, yaml.MappingNode):
            total = 1 + sum(size(k) + size(v) for k, v in n.value)
        else:
            total = 1
        if total > limit:
            raise InputTooLarge(f"more than {limit} YAML nodes once aliases are expanded")
        sizes[id(n)] = total
        return total

    return size(node) if node is not None else 0


def load_yaml(text, aliases=True):
    """yaml.safe_load within the bounds; InputTooLarge or yaml.YAMLError otherwise."""
    if len(text) > MAX_FILE_BYTES:
        raise InputTooLarge(f"larger than {MAX_FILE_BYTES >> 20} MiB")
    loader = (_BoundedLoader if aliases else _NoAliasLoader)(text)
    try:
        node = loader.get_single_node()
        expanded_size(node)
        return loader.construct_document(node) if node is not None else None
    finally:
        loader.dispose()
