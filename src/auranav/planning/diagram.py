"""Export a plan machine as a diagram (Mermaid or Graphviz DOT text).

Both are generated from the machine class's declared states and transitions, never written by
hand: Mermaid through python-statemachine's own renderer, DOT by walking the same declarations
(the library's DOT renderer needs pydot, which auranav does not depend on).
"""

from __future__ import annotations

from typing import Literal

from statemachine import StateMachine

DiagramFormat = Literal["mermaid", "dot"]


def transitions(machine: type[StateMachine]) -> list[tuple[str, str, str]]:
    """Return every declared transition as ``(source, target, event)``, in declaration order.

    Parameters
    ----------
    machine : StateMachine subclass
        The plan machine class.

    Returns
    -------
    list of (str, str, str)
        State ids and the event id.
    """
    out = []
    for state in machine.states:
        for transition in state.transitions:
            for event in transition.events:
                out.append((state.id, transition.target.id, str(event)))
    return out


def plan_diagram(machine: type[StateMachine], fmt: DiagramFormat = "mermaid") -> str:
    """Return the diagram text of ``machine``.

    Parameters
    ----------
    machine : StateMachine subclass
        The plan machine class (e.g. :class:`~auranav.planning.aal_plan.AalPlan`).
    fmt : {"mermaid", "dot"}
        Mermaid ``stateDiagram-v2`` or Graphviz ``digraph``.

    Returns
    -------
    str
    """
    if fmt == "mermaid":
        return format(machine, "mermaid")
    if fmt != "dot":
        raise ValueError(f"diagram format must be 'mermaid' or 'dot', got {fmt!r}")
    lines = [f"digraph {machine.__name__} {{", "    rankdir=LR;", "    start [shape=point];"]
    for state in machine.states:
        shape = "doublecircle" if state.final else "box"
        lines.append(f'    {state.id} [shape={shape}, label="{state.name}"];')
    assert machine.initial_state is not None
    lines.append(f"    start -> {machine.initial_state.id};")
    for source, target, event in transitions(machine):
        lines.append(f'    {source} -> {target} [label="{event}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
