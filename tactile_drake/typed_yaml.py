"""Typed YAML files, as the scenario and the sweep spec read them: plain YAML first (a
duplicate key or a syntax error is one line naming where), the caller's key check with
dotted names, then Drake's `yaml_load_typed` onto the defaults."""

import yaml
from pydrake.common.yaml import yaml_load_typed


class StrictLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a key given twice in one mapping (plain YAML keeps
    the last silently, so a typo'd second entry would override the first unseen) and
    reads a tagged value (`!Uniform {...}`) as the plain value it tags: tags are Drake's
    loader's to read, this pass only checks keys."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key '{key}'", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


StrictLoader.add_multi_constructor(
    "!", lambda loader, suffix, node: (loader.construct_mapping(node)
                                       if isinstance(node, yaml.MappingNode) else None))


def one_line(error):
    """A YAML error as 'problem (line L, column C)'."""
    mark = getattr(error, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
    return f"{getattr(error, 'problem', None) or error}{where}"


def load_typed(text, schema, defaults, source, check_keys, error_type, hint=""):
    """`defaults` with the YAML `text` loaded onto it as `schema`. `check_keys(data)`
    raises `error_type` for unknown keys; every other problem is `error_type` too, its
    message starting with `source` (and ending with `hint`)."""
    try:
        data = yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as e:
        raise error_type(f"{source}: not valid YAML: {one_line(e)}") from None
    if data is None:
        return defaults
    check_keys(data)
    try:
        return yaml_load_typed(schema=schema, data=text, defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise error_type(f"{source}: {e}{hint}") from None
