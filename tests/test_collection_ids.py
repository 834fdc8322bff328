"""Every collected test has its own node id (tests/conftest.py): pytest-xdist runs only the first
of several tests that share one, silently (it looks work up by ``collection.index(nodeid)``)."""

from __future__ import annotations

from _pytest.nodeid import NodeId

from tests.conftest import _operation_node_ids, duplicate_node_ids


class _Item:
    """The two attributes of a pytest item the hooks read (``id``, ``nodeid``), as pytest 9.2 has them."""

    def __init__(self, nodeid: str, label: str | None = None):
        self._id = NodeId.parse(nodeid)
        self.operation_label = label

    @property
    def id(self) -> NodeId:
        return self._id

    @property
    def nodeid(self) -> str:
        return str(self._id)


_item = _Item


def test_duplicate_node_ids_are_found_with_their_counts():
    items = [_item("t.py::a"), _item("t.py::b"), _item("t.py::a"), _item("t.py::a"), _item("t.py::c[1]")]
    assert duplicate_node_ids(items) == {"t.py::a": 3}
    assert duplicate_node_ids(items[1:2] + items[4:]) == {}


def test_schemathesis_items_get_their_operation_as_the_id_parameter():
    # the ids schemathesis 4.32 + pytest 9.2 produce: the bare function id for every operation
    items = [_item("t.py::test_api", "POST /api/v1/headon"), _item("t.py::test_api", "GET /api/v1/jobs"),
             _item("t.py::test_plain"), _item("t.py::test_param[x]", "GET /x")]
    assert len(duplicate_node_ids(items)) == 1
    _operation_node_ids(items)
    assert [i.nodeid for i in items] == ["t.py::test_api[POST /api/v1/headon]", "t.py::test_api[GET /api/v1/jobs]",
                                        "t.py::test_plain", "t.py::test_param[x]"]
    assert duplicate_node_ids(items) == {}

