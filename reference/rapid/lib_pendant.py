"""The FlexPendant: TPWrite, TPErase, and dialogs answered from a script: TPReadFK, TPReadNum, TPReadDnum, UIMsgBox,
UIMessageBox, UINumEntry, UIAlphaEntry (DESIGN.md, "Pendant dialogs").

The operator is a list of answers (``VirtualController(pendant_answers=[...])``, ``fswgen run
--answer``), consumed in order, one per dialog. The dialog appears in ``tp_lines``: the text lines
of the question, then one line ``>> ANSWER``.
"""
from __future__ import annotations

import collections
import math

from . import runtime as RT
from .calls import call, call_all
from .errors import ERRNUM, FatalError, run_error
from .registry import builtin

TIMEOUT = "<timeout>"     # a scripted answer: the operator does not answer (until \MaxTime)

# Values as recalled from ABB's data type pages (programs compare with the names).
_BUTTONS = {-1.0: [], 0.0: ["OK"], 1.0: ["Abort", "Retry", "Ignore"], 2.0: ["OK", "Cancel"],
            3.0: ["Retry", "Cancel"], 4.0: ["Yes", "No"], 5.0: ["Yes", "No", "Cancel"]}
_RESULT = {"OK": 1.0, "Abort": 2.0, "Retry": 3.0, "Ignore": 4.0, "Cancel": 5.0, "Yes": 6.0, "No": 7.0}
for _name in ("btnres", "buttondata", "icondata"):
    builtin(_name, "type", value="num")
# listitem (UIListView): a predefined record [image, text] (recalled)
builtin("listitem", "type", value=[("image", "string"), ("text", "string")])
for _name, _value in {
    "btnNone": -1, "btnOK": 0, "btnAbrtRtryIgn": 1, "btnOKCancel": 2, "btnRetryCancel": 3, "btnYesNo": 4,
    "btnYesNoCancel": 5, "resUnkwn": 0, **{f"res{k}": v for k, v in _RESULT.items()},
    "iconNone": 0, "iconInfo": 1, "iconWarning": 2, "iconError": 3, "iconQuestion": 4,
}.items():
    builtin(_name, "data", value=("num", _value))
builtin("stEmpty", "data", value=("string", ""))

_BREAKS = "\\num MaxTime, \\signaldi DIBreak, \\signaldo DOBreak, \\VAR errnum BreakFlag"
_TEXT = "\\string Header, \\string Message | \\string MsgArray{*}, \\switch Wrap, \\icondata Icon"


_BREAK_ERRORS = ("ERR_TP_MAXTIME", "ERR_TP_DIBREAK", "ERR_TP_DOBREAK", "ERR_TP_NO_CLIENT")
builtin("TPWrite", "instruction", "string String, \\num Num | \\bool Bool | \\pos Pos | \\orient Orient | "
        "\\dnum Dnum", code=call("_b_tpwrite", "string", "num", "bool", "pos", "orient", "dnum"))
# tp_lines is everything written; an erase of the screen is recorded there as its time
# (RunResult.tp_erases_s), so what the operator saw last is what follows the last erase.
builtin("TPErase", "instruction", code=call("_b_tperase"))
builtin("TPReadFK", "instruction", "INOUT num TPAnswer, string TPText, string TPFK1, string TPFK2, string TPFK3, "
        "string TPFK4, string TPFK5, " + _BREAKS, code=call_all("_b_tpreadfk"), errors=_BREAK_ERRORS)
builtin("TPReadNum", "instruction", "INOUT num TPAnswer, string TPText, " + _BREAKS, code=call_all("_b_tpreadnum"),
        errors=_BREAK_ERRORS)
builtin("TPReadDnum", "instruction", "INOUT dnum TPAnswer, string TPText, " + _BREAKS,
        code=call_all("_b_tpreaddnum"), errors=_BREAK_ERRORS, irc5_only=True)
builtin("UIMsgBox", "instruction", "\\string Header, string MsgLine1, \\string MsgLine2, \\string MsgLine3, "
        "\\string MsgLine4, \\string MsgLine5, \\switch Wrap, \\buttondata Buttons, "
        "\\icondata Icon, \\string Image, \\VAR btnres Result, " + _BREAKS, code=call_all("_b_uimsgbox"),
        errors=_BREAK_ERRORS)
builtin("UIMessageBox", "function", _TEXT + ", \\buttondata Buttons | \\string BtnArray{*}, \\btnres DefaultBtn, "
        "\\string Image, " + _BREAKS, returns="num", code=call_all("_b_uimessagebox"), errors=_BREAK_ERRORS)
builtin("UINumEntry", "function", _TEXT + ", \\num InitValue, \\num MinValue, \\num MaxValue, \\switch AsInteger, "
        + _BREAKS, returns="num", code=call_all("_b_uinumentry"),
        errors=_BREAK_ERRORS + ("ERR_UI_INITVALUE", "ERR_UI_MAXMIN", "ERR_UI_NOTINT"))
builtin("UIListView", "function", "\\VAR btnres Result, \\string Header, listitem ListItems{*}, "
        "\\buttondata Buttons | \\string BtnArray{*}, \\icondata Icon, \\num DefaultIndex, " + _BREAKS,
        returns="num", code=call_all("_b_uilistview"), errors=_BREAK_ERRORS)
builtin("UIAlphaEntry", "function", _TEXT + ", \\string InitString, " + _BREAKS, returns="string",
        code=call_all("_b_uialphaentry"), errors=_BREAK_ERRORS)


def _set(ref, value):
    if ref is not None:
        ref[0][ref[1]] = value


class PendantMixin:
    """The operator at the FlexPendant, played by a list of answers."""

    def _pendant_init(self, answers):
        if answers is not None and (isinstance(answers, str) or not all(isinstance(a, str) for a in answers)):
            raise ValueError("pendant_answers must be a list of strings")
        self.pendant_script = list(answers or [])

    def _pendant_reset(self):
        self._answers = collections.deque(self.pendant_script)
        self._answer_no = 0
        self.tp_erases_s: list[float] = []   # TPErase: the simulated times the screen was cleared

    def _b_tperase(self):
        self._count_record()
        self.tp_erases_s.append(self.now / 1e6)

    def _tp_line(self, line: str):
        self._count_record()
        self.tp_lines.append(line)
        if self.hooks.tpwrite is not None:
            self.hooks.tpwrite(line)

    def _b_tpwrite(self, s, num, bool_, pos, orient, dnum):
        self.io_count += 1
        self._tp_line(s + RT.fmt_optional(num, bool_, pos, orient, dnum))

    def _ask(self, kind, lines, maxtime, dibreak, dobreak, breakflag):
        """Show a dialog and take the next answer. Returns the answer text, or None when a break
        (\\MaxTime, \\DIBreak, \\DOBreak) ended the dialog and \\BreakFlag holds its error;
        without \\BreakFlag the break is raised as the RAPID error."""
        self.io_count += 1
        for ln in lines:
            if ln is not RT.ABSENT and ln:
                self._tp_line(ln)
        _set(breakflag, 0.0)
        err = None
        if dibreak is not RT.ABSENT and self._b_dinput(dibreak) == 1.0:
            err = "ERR_TP_DIBREAK"     # the input is already 1: the dialog ends at once
        elif dobreak is not RT.ABSENT and self.sig_values.get(dobreak, 0.0) == 1.0:
            err = "ERR_TP_DOBREAK"
        else:
            ans = self._answers.popleft() if self._answers else None
            self._answer_no += 1
            if ans is not None and ans != TIMEOUT:
                return ans
            if maxtime is RT.ABSENT:
                if ans is None:
                    raise FatalError("ERR_TP_NO_CLIENT", f"no pendant answer left for {kind}: the"
                                                         f" {len(self.pendant_script)} answer(s) given are used up"
                                                         f" (--answer / pendant_answers)")
                # nobody answers and nothing ends the dialog: it waits until the time limit
                self._tp_line(">> (no answer)")
                self._advance_to(self.halt_us + 1)
            if not maxtime >= 0:
                raise run_error("ERR_ARGVALERR", f"\\MaxTime {maxtime:g} s")
            self._wait_us(self._us(maxtime, "\\MaxTime"))
            err = "ERR_TP_MAXTIME"
        self._tp_line(f">> {err}")
        if breakflag is not None:
            _set(breakflag, ERRNUM[err])
            return None
        raise run_error(err, f"{kind} ended by {err[7:].lower()}")

    def _bad_answer(self, kind, ans, why):
        raise FatalError("ERR_ANSWER", f"pendant answer {self._answer_no} {ans!r} for {kind}: {why}")

    def _number(self, kind, ans, dnum=False) -> float:
        v = RT.parse_num(ans, dnum)
        if v is None:
            self._bad_answer(kind, ans, "not a number (or outside the range of a num)")
        return v

    # ------------------------------------------------------------ TPReadFK / TPReadNum
    def _b_tpreadfk(self, answer, text, fk1, fk2, fk3, fk4, fk5, maxtime, dibreak, dobreak, breakflag):
        keys = [fk1, fk2, fk3, fk4, fk5]
        ans = self._ask("TPReadFK", [text], maxtime, dibreak, dobreak, breakflag)
        if ans is None:
            return
        s = ans.strip()
        if s in ("1", "2", "3", "4", "5"):
            k = int(s)
        else:
            named = [i + 1 for i, t in enumerate(keys) if t and t.lower() == s.lower()]
            if not named:
                self._bad_answer("TPReadFK", ans, "not a function key number 1-5 or the text of a key")
            k = named[0]
        if not keys[k - 1]:
            self._bad_answer("TPReadFK", ans, f"function key {k} has no text (it cannot be pressed)")
        self._tp_line(f">> {k} {keys[k - 1]}")
        _set(answer, float(k))

    def _b_tpreadnum(self, answer, text, maxtime, dibreak, dobreak, breakflag, dnum=False):
        kind = "TPReadDnum" if dnum else "TPReadNum"
        ans = self._ask(kind, [text], maxtime, dibreak, dobreak, breakflag)
        if ans is None:
            return
        v = self._number(kind, ans, dnum)
        self._tp_line(f">> {RT.fmt_dnum(v) if dnum else RT.fmt_num(v)}")
        _set(answer, v)

    def _b_tpreaddnum(self, answer, text, maxtime, dibreak, dobreak, breakflag):
        self._b_tpreadnum(answer, text, maxtime, dibreak, dobreak, breakflag, dnum=True)

    # ------------------------------------------------------------ message boxes
    def _button(self, kind, ans, labels):
        s = ans.strip()
        for i, lab in enumerate(labels):
            if s.lower() == lab.lower() or s == str(i + 1):
                return i
        self._bad_answer(kind, ans, "not one of the buttons " + (", ".join(labels) or "(none)")
                         + " (a button's text or its number from the left)")

    @staticmethod
    def _labels(buttons):
        b = 0.0 if buttons is RT.ABSENT else buttons
        if b not in _BUTTONS:
            raise run_error("ERR_ARGVALERR", f"\\Buttons {b:g} is not a buttondata value")
        return _BUTTONS[b]

    def _b_uimsgbox(self, header, l1, l2, l3, l4, l5, wrap, buttons, icon, image, result,
                    maxtime, dibreak, dobreak, breakflag):
        labels = self._labels(buttons)
        _set(result, 0.0)
        ans = self._ask("UIMsgBox", [header, l1, l2, l3, l4, l5], maxtime, dibreak, dobreak, breakflag)
        if ans is None:
            return
        lab = labels[self._button("UIMsgBox", ans, labels)]
        self._tp_line(f">> {lab}")
        _set(result, _RESULT[lab])

    @staticmethod
    def _message(header, message, msgarray):
        lines = [header]
        lines += list(msgarray) if msgarray is not RT.ABSENT else [message]
        return lines

    def _b_uimessagebox(self, header, message, msgarray, wrap, icon, buttons, btnarray, defaultbtn,
                        image, maxtime, dibreak, dobreak, breakflag):
        labels = list(btnarray) if btnarray is not RT.ABSENT else self._labels(buttons)
        ans = self._ask("UIMessageBox", self._message(header, message, msgarray), maxtime, dibreak,
                        dobreak, breakflag)
        if ans is None:   # interrupted: \DefaultBtn is the value returned (recalled)
            return 0.0 if defaultbtn is RT.ABSENT else defaultbtn
        i = self._button("UIMessageBox", ans, labels)
        self._tp_line(f">> {labels[i]}")
        return float(i + 1) if btnarray is not RT.ABSENT else _RESULT[labels[i]]

    def _b_uinumentry(self, header, message, msgarray, wrap, icon, initvalue, minvalue, maxvalue,
                      asinteger, maxtime, dibreak, dobreak, breakflag):
        lo = -math.inf if minvalue is RT.ABSENT else minvalue
        hi = math.inf if maxvalue is RT.ABSENT else maxvalue
        if lo > hi:
            raise run_error("ERR_UI_MAXMIN", f"\\MinValue {lo:g} is above \\MaxValue {hi:g}")
        init = 0.0 if initvalue is RT.ABSENT else initvalue
        if initvalue is not RT.ABSENT and not lo <= init <= hi:
            raise run_error("ERR_UI_INITVALUE", f"\\InitValue {init:g} is outside {lo:g}..{hi:g}")
        if asinteger is not RT.ABSENT and not (math.isfinite(init) and init == int(init)):
            raise run_error("ERR_UI_NOTINT", f"\\InitValue {init:g} is not an integer (\\AsInteger)")
        ans = self._ask("UINumEntry", self._message(header, message, msgarray), maxtime, dibreak,
                        dobreak, breakflag)
        if ans is None:
            return init
        v = self._number("UINumEntry", ans)
        if not lo <= v <= hi:
            self._bad_answer("UINumEntry", ans, f"outside {lo:g}..{hi:g} (the pendant does not accept it)")
        if asinteger is not RT.ABSENT and v != int(v):   # v is finite (parse_num)
            self._bad_answer("UINumEntry", ans, "not an integer (\\AsInteger)")
        self._tp_line(f">> {RT.fmt_num(v)}")
        return v

    def _b_uilistview(self, result, header, items, buttons, btnarray, icon, defaultindex, maxtime, dibreak,
                      dobreak, breakflag):
        """The answer is the item (its text or number), then optionally ``|`` and the button; with
        no \\Buttons / \\BtnArray choosing the item ends the dialog (resUnkwn in \\Result)."""
        texts = [it[1] for it in items]
        labels = [] if buttons is RT.ABSENT and btnarray is RT.ABSENT else (
            list(btnarray) if btnarray is not RT.ABSENT else self._labels(buttons))
        _set(result, 0.0)
        ans = self._ask("UIListView", [header] + [f"{i + 1} {t}" for i, t in enumerate(texts)], maxtime,
                        dibreak, dobreak, breakflag)
        if ans is None:   # interrupted: \DefaultIndex (recalled), else 0
            return 0.0 if defaultindex is RT.ABSENT else defaultindex
        item, _, button = ans.partition("|")
        k = self._button("UIListView", item, texts)
        shown = texts[k]
        if labels:
            b = self._button("UIListView", button, labels) if button.strip() else 0
            _set(result, float(b + 1) if btnarray is not RT.ABSENT else _RESULT[labels[b]])
            shown += f" | {labels[b]}"
        self._tp_line(f">> {k + 1} {shown}")
        return float(k + 1)

    def _b_uialphaentry(self, header, message, msgarray, wrap, icon, initstring, maxtime, dibreak,
                        dobreak, breakflag):
        ans = self._ask("UIAlphaEntry", self._message(header, message, msgarray), maxtime, dibreak,
                        dobreak, breakflag)
        if ans is None:
            return "" if initstring is RT.ABSENT else initstring
        if len(ans) > RT.STRMAX:
            self._bad_answer("UIAlphaEntry", ans, f"longer than {RT.STRMAX} characters")
        self._tp_line(f">> {ans}")
        return ans
