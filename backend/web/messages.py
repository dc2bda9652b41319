"""The message catalogue of the scripts: one dict per language, embedded in every page.

The keys are what frontend/src/i18n.js looks up; the values go through Django's gettext,
so the Japanese lives in one place (locale/ja/LC_MESSAGES/django.po) for templates and
scripts alike. `{name}` placeholders are filled in by the script.
"""

from __future__ import annotations

from typing import Any

from django.utils.translation import gettext_lazy as _

MESSAGES = {
    # Buyo-fu terms
    "term.symbol": _("Buyo-fu symbol"),
    "term.primitive": _("motion primitive"),
    "term.boundary": _("boundary"),
    "part.HD": _("head"),
    "part.BD": _("torso"),
    "part.RAM": _("right arm"),
    "part.LAM": _("left arm"),
    "part.LG": _("legs"),
    "case.1": _("case 1: deceleration → constant speed"),
    "case.2": _("case 2: constant speed → acceleration"),
    "case.3": _("case 3: deceleration → acceleration"),
    "case.4": _("case 4: rotation extremum"),
    "case.5": _("case 5: speed minimum"),
    "case.6": _("case 6: rest onset"),
    "case.7": _("case 7: rest offset"),
    "case.0": _("manual"),
    # library
    "library.empty": _("No captures match these filters."),
    "library.count": _("Captures: {n}"),
    "library.page": _("page {page} of {pages}"),
    "library.untitled": _("(untitled)"),
    "library.noPerformer": _("performer unknown"),
    "library.noGenre": _("no genre"),
    "card.performer": _("Performer"),
    "card.genre": _("Genre"),
    "card.duration": _("Duration"),
    # upload
    "upload.chosen": _("Chosen: {name} ({size})"),
    "upload.noFile": _("Choose a motion file first."),
    "upload.sending": _("Uploading… {pct} %"),
    "upload.reading": _("Upload done; the server is reading the file…"),
    "upload.queued": _("Segmentation queued…"),
    "upload.running": _("Segmenting… {pct} %"),
    "upload.succeeded": _("Done."),
    "upload.failed": _("The run failed: {error}"),
    "upload.open": _("Open the capture"),
    # player
    "player.play": _("Play"),
    "player.pause": _("Pause"),
    "player.frame": _("frame {frame} / {last}"),
    "player.loading": _("Loading motion…"),
    "player.noWebgl": _("This browser cannot draw WebGL; the 3-D player is unavailable."),
    # capture
    "capture.notFound": _("This capture does not exist or is private: sign in to see your own."),
    "capture.signIn": _("Sign in"),
    "capture.loadError": _("Could not load the capture: {error}"),
    "lane.unavailable": _("not available: {reason}"),
    "lane.block": _("{part} primitive {index}: {start} – {end} s ({duration} s)"),
    "lane.tick": _("boundary at {time} s (frame {frame}); {cases}"),
    "lane.filled": _("in a short gap of missing samples that was filled in: less certain"),
    "legend.filled": _("hatched: in a filled gap"),
    "lane.select": _("Select this part: [ and ] jump to its boundaries; its limbs are highlighted"),
    "ruler.loopHint": _("Drag here for a loop range"),
    "ruler.frames": _("frames"),
    "ruler.valueText": _("{from} s to {to} s shown"),
    # runs
    "status.queued": _("queued"),
    "status.running": _("running"),
    "status.succeeded": _("succeeded"),
    "status.failed": _("failed"),
    "status.canceled": _("canceled"),
    "runs.none": _("No runs yet."),
    "runs.manual": _("manual"),
    "runs.started": _("Run started."),
    "runs.progress": _("{status} {pct} %"),
    "runs.current": _("shown"),
    "runs.show": _("Show"),
    "runs.noCurves": _("This run has no feature curves (manual run or not finished)."),
    "runs.waiting": _("Waiting for the run to finish…"),
    "compare.pick": _("Choose two runs to compare."),
    "compare.summary": _(
        "{part}: {added} added, {removed} removed, {shifted} shifted, {same} same"
    ),
    "compare.added": _("added"),
    "compare.removed": _("removed"),
    "compare.shifted": _("shifted"),
    # edit
    "edit.saved": _("Saved as manual run {id}."),
    "edit.nothing": _("Nothing to save: start editing from a run."),
    "edit.help": _(
        "Drag a boundary tick to move it; double-click a lane to add one at that time; "
        "with a tick focused, ← and → move it one frame a press and Delete removes it. "
        "Unsaved corrections are kept in this browser until you save or discard them."
    ),
    "edit.selected": _("Selected boundary: {part} at {time} s (frame {frame})"),
    # score
    "score.none": _("Save a manual run to score runs against it."),
    "score.unavailable": _("not scored: {reason}"),
    # capture page: corrections kept, runs told apart (cap-edit)
    "edit.tooShort": _(
        "Refused: {part} would get a primitive {start}–{end} s of {duration} s, shorter "
        "than the method's minimum of {min} s."
    ),
    "edit.leave": _(
        "You have unsaved boundary corrections. Leave this page? They stay in this browser "
        "and come back when you return."
    ),
    "edit.discardConfirm": _("Discard your unsaved boundary corrections?"),
    "edit.draftRestored": _(
        "Restored your unsaved correction from {when} UTC (started from run {run}). "
        "Save it as a manual run, or discard it."
    ),
    "edit.draftRestoredNow": _("Your unsaved correction is back."),
    "edit.draftKept": _("Another run is shown: your unsaved correction is kept in this browser."),
    "edit.draftRestore": _("Restore it"),
    "edit.draftDiscard": _("Discard the correction"),
    "edit.draftDiscarded": _("The unsaved correction was discarded."),
    "runs.defaults": _("default parameters"),
    "runs.hand": _("by hand"),
    "runs.thrDFrames": _("= {frames} frames at the paper's 30 fps"),
    "runs.rename": _("Name…"),
    "runs.labelFor": _("Name of run {run}"),
    "runs.labelSave": _("Save name"),
    "runs.labelCancel": _("Cancel"),
    "runs.labelSaved": _("Run name saved."),
    "units.share": _("share"),
    "compare.same": _("same"),
    "compare.tableCaption": _("Runs A and B side by side"),
    "compare.what": _("What"),
    "compare.runA": _("Run A"),
    "compare.runB": _("Run B"),
    "compare.label": _("Name"),
    "compare.method": _("Method"),
    "compare.differs": _("A and B differ"),
    "compare.sameParams": _("Both runs use the method's default parameters."),
    "compare.countsHead": _("Primitives per part (count)"),
    "compare.countsCaption": _("Boundaries of B against A, per part (count)"),
    "compare.part": _("Part"),
    "compare.meanShift": _("mean |shift| (s)"),
    "compare.unavailable.A": _("not available in run A"),
    "compare.unavailable.B": _("not available in run B"),
    "compare.unavailable.both": _("not available in either run"),
    "compare.listFor": _("List for {part} ({n})"),
    "score.part": _("Part"),
    "score.legend": _("What the columns mean"),
    "score.caption": _("{run} against {against} (tolerance ±{tol} s)"),
    "score.head.p": _(
        "Precision: the share of this run's boundaries that match a manual one within the "
        "tolerance (0–1)"
    ),
    "score.head.r": _(
        "Recall: the share of the manual boundaries this run matches within the tolerance (0–1)"
    ),
    "score.head.f1": _("F1: the harmonic mean of precision and recall (0–1)"),
    "score.head.offset": _(
        "Δ s: the mean signed offset of matched boundaries, this run minus manual, in seconds"
    ),
    "score.head.cn": _(
        "C_n %: the paper's correct-detection rate, the share of manual boundaries with a "
        "detection within the tolerance, in percent"
    ),
    "score.head.en": _(
        "E_n s: the paper's error, the mean distance from a manual boundary to its nearest "
        "detection, in seconds (computed in 30 fps frames as the paper does)"
    ),
    # marker mapping (C3D captures)
    "role.head": _("head"),
    "role.chest": _("chest"),
    "role.root": _("waist (root)"),
    "role.right_hand": _("right hand"),
    "role.left_hand": _("left hand"),
    "role.right_foot": _("right foot"),
    "role.left_foot": _("left foot"),
    "role.right_shoulder": _("right shoulder"),
    "role.right_elbow": _("right elbow"),
    "role.left_shoulder": _("left shoulder"),
    "role.left_elbow": _("left elbow"),
    "role.right_knee": _("right knee"),
    "role.left_knee": _("left knee"),
    "role.neck": _("neck"),
    "role.right_hip": _("right hip"),
    "role.left_hip": _("left hip"),
    "markers.add": _("add a marker…"),
    "markers.addTo": _("Add a marker to {role}"),
    "markers.remove": _("Take {label} away from {role}"),
    "markers.coverage": _("Parts with markers: {have}. Still without: {missing}."),
    "markers.coverageAll": _("All five parts have markers."),
    "markers.sourceInferred": _(
        "No shipped marker map fits: the map was inferred from the labels, as listed below."
    ),
    "markers.sourceMap": _("Read with the marker map {name} ({source})."),
    "markers.sourceNone": _("No marker label names a body part: map the markers here."),
    "markers.unused": _("unused"),
    "markers.kind.given": _("given with the upload"),
    "markers.kind.default": _("shipped with the archive"),
    "markers.kind.inferred": _("inferred from the labels"),
    "markers.kind.none": _("none"),
    "markers.defaultName": _("capture map"),
    "markers.madeInBrowser": _("mapped in the browser"),
    "markers.applying": _("Saving the map and starting a run…"),
    "markers.applied": _("Map saved; the run is going. The page reloads when it is done."),
    "markers.nameFirst": _("Give the map a name first."),
    "markers.savedNamed": _("Saved as the named map {name}."),
    # archives (export, import)
    "archives.noCaptures": _("No captures you may read yet."),
    "archives.pickFirst": _("Select at least one capture."),
    "archives.noFile": _("Choose an archive (.zip) or an ELAN file (.eaf) first."),
    "archives.eafNeedsCapture": _("An ELAN file imports as a manual run: choose its capture."),
    "archives.exportQueued": _("Export queued…"),
    "archives.exportRunning": _("Exporting… {pct} %"),
    "archives.exportDone": _(
        "Done: {size}, {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.failed": _("Failed: {error}"),
    "archives.canceled": _("Canceled."),
    "archives.sending": _("Uploading… {pct} %"),
    "archives.importQueued": _("Import queued…"),
    "archives.importRunning": _("Importing… {pct} %"),
    "archives.nothingAdded": _("Done: nothing added, every record of the archive is here already."),
    "archives.added": _(
        "Done: added {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.addedRun": _("Done: added the manual run {run}."),
    "archives.export": _("export"),
    "archives.import": _("import of {name}"),
    "archives.job": _("{kind}, {when}: {status}"),
    "archives.download": _("download"),
    "archives.none": _("None yet."),
    # notations (舞踊譜)
    "notation.laneOf": _("lane of the {part}"),
    "notation.unknown": _("unknown"),
    "notation.primitive": _("primitive"),
    "notation.itemSpan": _("frames {start} + {length} ({seconds} s)"),
    "notation.stretch": _("Drag to stretch"),
    "notation.refused": _("{code} cannot be placed: {why}"),
    "notation.wrongLane": _("{code} is a symbol of the {part}: drop it on that lane."),
    "notation.occupied": _("That place on the lane is taken."),
    "notation.unsaved": _("Unsaved changes"),
    "notation.saving": _("Saving…"),
    "notation.saved": _("Saved."),
    "notation.generating": _("Generating the motion…"),
    "notation.transcribing": _("Transcribing…"),
    "notation.generated": _("Generated: {frames} frames, {seconds} s."),
    "notation.nothingToPlay": _("Place a symbol on a lane to generate motion."),
    "notation.noRotations": _("no joint rotations (C3D)"),
    "notation.symbolCount": _("Symbols: {n}"),
    "notation.noSymbols": _("No symbols yet: confirm symbols on the symbol pages first."),
    "notation.notFound": _("This notation does not exist, or it is private."),
    "notation.loadError": _("The notation could not be loaded: {error}"),
    "notation.by": _("by {owner}"),
    "notation.draftOf": _("draft transcribed from a capture: {n} placed, {unknown} unknown"),
    "notation.readOnly": _("read only"),
    "notation.listTitle": _("Notations (舞踊譜)"),
    "notation.listEmpty": _("No notations yet."),
    "notation.newTitle": _("Untitled notation"),
    "notation.items": _("{n} items"),
    # symbols: the suggestion gallery, a symbol page, the primitive library (sym-web)
    "clip.label": _("Clip: {what}"),
    "clip.loadError": _("Could not load the motion: {error}"),
    "clip.play": _("Play"),
    "clip.playAlone": _("Play alone"),
    "gallery.byCurator": _("set by the curator"),
    "gallery.byMethod": _("chosen by the method"),
    "gallery.cluster": _("Cluster {n}"),
    "gallery.code": _("Code"),
    "gallery.codeAuto": _("automatic"),
    "gallery.confirm": _("Confirm as symbol"),
    "gallery.confirmed": _("Confirmed: the cluster is a symbol now."),
    "gallery.count": _("{n} primitives"),
    "gallery.err.changedElsewhere": _(
        "These clusters were changed in another window: they are shown as saved there. Make the change again."
    ),
    "gallery.err.chooseMove": _("Tick the primitives to move first."),
    "gallery.err.chooseSplit": _("Tick the primitives to split off first."),
    "gallery.err.confirmed": _("This cluster is a symbol already: change it as a symbol."),
    "gallery.err.mergeSelf": _("Choose another cluster to merge with."),
    "gallery.err.moveSelf": _("Choose another cluster to move to."),
    "gallery.err.noCluster": _("There is no cluster {key} (any more)."),
    "gallery.err.noise": _("These primitives join no cluster: move them into one first."),
    "gallery.err.splitAll": _("A split keeps members on both sides: leave at least one unticked."),
    "gallery.exemplar": _("exemplar"),
    "gallery.isSymbol": _("confirmed symbol"),
    "gallery.merge": _("Merge"),
    "gallery.mergeDone": _("Merged."),
    "gallery.mergeWith": _("Merge with"),
    "gallery.move": _("Move ticked"),
    "gallery.moveDone": _("Moved."),
    "gallery.moveTo": _("to"),
    "gallery.noise": _("Joined no cluster"),
    "gallery.namesSaved": _(
        "The names are saved with the cluster; they are the symbol's when you confirm it."
    ),
    "gallery.rename": _("Rename"),
    "gallery.renamed": _("Renamed."),
    "gallery.resetAsk": _(
        "Undo every change to the clusters not yet confirmed and show the method's suggestion again? Confirmed symbols stay."
    ),
    "gallery.resetDone": _("Back to the method's suggestion."),
    "gallery.saved": _(
        "Your changes to these clusters are saved ({when}, {who}); the method's suggestion is kept."
    ),
    "gallery.showAll": _("Show all {n}"),
    "gallery.showFewer": _("Show fewer"),
    "gallery.split": _("Split ticked off"),
    "gallery.splitSymbol": _("Split ticked into a new symbol"),
    "gallery.splitDone": _("Split."),
    "gallery.summary": _(
        "{part}: {n} symbols suggested ({chosen}) by {method}; {clusters} clusters, {confirmed} confirmed."
    ),
    "gallery.titleEn": _("Title (English)"),
    "gallery.titleJa": _("Title (Japanese)"),
    "gallery.unedited": _(
        "The method's suggestion, not changed yet; your changes are saved as you make them."
    ),
    "gallery.working": _("Working…"),
    "history.confirmed": _("confirmed from a suggestion ({n} members)"),
    "history.created": _("created ({n} members)"),
    "history.deleted": _("deleted"),
    "history.edited": _("edited: {changes}"),
    "history.member_added": _("{n} members added"),
    "history.member_removed": _("{n} members removed"),
    "history.merged": _("{other} merged into this one ({n} members)"),
    "history.splitFrom": _("split off {other} with {n} members"),
    "history.mergedInto": _("merged into {other}"),
    "history.movedOut": _("{n} members moved to another symbol"),
    "history.other": _("{kind}"),
    "history.renamed": _("renamed: {changes}"),
    "history.split": _("split: {n} members to {other}"),
    "lib.badDuration": _("A duration is a number of seconds, 0 or more."),
    "lib.badGenre": _("A genre is a code such as 1.6."),
    "lib.count": _("Primitives: {n}"),
    "lib.empty": _("No primitives match these filters."),
    "lib.minAboveMax": _("The minimum duration is above the maximum."),
    "lib.noTitle": _("(no title yet)"),
    "lib.noSymbols": _("No symbols yet: confirm some from suggestions."),
    "lib.noSymbolsFound": _("No symbol's code or title contains “{q}”."),
    "lib.playMembers": _("Play members"),
    "lib.playingOne": _("Playing (looped): {what}"),
    "lib.playingSymbol": _("{title}: member {i} of {n}, {what}"),
    "lib.showPrimitives": _("Show its primitives"),
    "lib.similar": _("Similar"),
    "lib.symbolMeta": _("{part} · {n} members"),
    "lib.symbolsCount": _("Symbols: {n} (showing {shown})"),
    "similar.distance": _("distance {d}"),
    "similar.error": _("Could not load similar primitives: {error}"),
    "similar.heading": _("Similar primitives"),
    "similar.loading": _("Loading…"),
    "similar.none": _("No similar primitives (the primitive may be the only one of its part)."),
    "similar.of": _("Nearest first, to {what}"),
    "similar.part": _("Part"),
    "similar.pick": _("Choose a primitive to see the ones most like it."),
    "similar.playOne": _("Play similar primitive {n}"),
    "similar.thisOne": _("this primitive"),
    "suggest.canceled": _("Canceled."),
    "suggest.canceling": _("Canceling…"),
    "suggest.chosen": _("{n} of {total} chosen"),
    "suggest.done": _("Done: {n} symbols suggested."),
    "suggest.earlierItem": _("{part} · {when} · {status} · {n} symbols"),
    "suggest.earlierItemNoN": _("{part} · {when} · {status}"),
    "suggest.failed": _("The clustering failed: {error}"),
    "suggest.noCaptures": _("Choose at least one capture."),
    "suggest.noneYet": _("None yet."),
    "suggest.progress": _("Clustering: {status} {pct} %"),
    "suggest.refused": _("Not started: {error}"),
    "symbol.code": _("Code"),
    "symbol.descriptionEn": _("Description (English)"),
    "symbol.descriptionJa": _("Description (Japanese)"),
    "symbol.exemplar": _("Exemplar"),
    "symbol.loadError": _("Could not load the symbol: {error}"),
    "symbol.meta": _("{part} · {n} members · {owner} · {visibility}"),
    "symbol.noHistory": _("No history."),
    "symbol.noMembers": _("This symbol has no members you may see."),
    "symbol.notFound": _("This symbol does not exist or is private: sign in to see your own."),
    "symbol.nowPlaying": _("Member {i} of {n}: {what}"),
    "symbol.part": _("Body part"),
    "symbol.playMember": _("Play member {n} alone"),
    "symbol.playingOne": _("Playing alone (looped): {what}"),
    "symbol.saved": _("Saved."),
    "symbol.similar": _("Similar"),
    "symbol.updated": _("Last changed"),
    # cap-small: the meta line, visibility, formats, run labels, library cards
    "capture.meta": _("{format} · {fps} fps · {frames} frames · {duration}"),
    "visibility.private": _("private"),
    "visibility.internal": _("internal"),
    "visibility.public": _("public"),
    "source.hand": _("by hand"),
    "source.truth": _("truth file {name}"),
    "runs.label": _("{what} · {when} · {id}"),
    "card.primitives": _("Primitives"),
    "card.primitivesCount": _("{n} (current run)"),
    "card.noRun": _("no current run"),
    "card.latestRun": _("latest run: {method} {status}"),
    "card.poses": _("Poses across the take"),
    "library.sort": _("Sort by"),
    "upload.files": _("{n} files chosen"),
    "upload.batchItem": _("{name}: {status}"),
    "upload.batchDone": _("{ok} of {n} uploaded and segmented."),
    "upload.summary": _(
        "Read: {frames} frames at {fps} fps, {points} points, numbers in {units}, {up} up."
    ),
    "upload.warning": _("warning"),
    "upload.assumption": _("assumed"),
    # the capture's ingest report panel
    "report.format": _("Format"),
    "report.frames": _("Frames"),
    "report.framesValue": _("{frames} frames at {fps} fps"),
    "report.fileFps": _("(the file says {fps} fps)"),
    "report.units": _("Units"),
    "report.unitsValue": _("{units} (× {scale} to metres)"),
    "report.up": _("Up axis"),
    "report.upSource.format": _("the format's convention"),
    "report.upSource.override": _("given at upload"),
    "report.upSource.parameter": _("stated in the file"),
    "report.upSource.assumed": _("assumed"),
    "report.rotations": _("Rotation orders"),
    "report.mixed": _("mixed"),
    "report.points": _("Points"),
    "report.unmapped": _("not mapped"),
    "report.missing": _("Missing samples"),
    "report.more": _("and {n} more"),
    # the capture's metadata panel
    "meta.saved": _("Metadata saved."),
    "meta.deleteConfirm": _("Delete this capture, its files and every run? This cannot be undone."),
    "meta.deleted": _("Deleted. Back to the library…"),
    "meta.none": _("—"),
    "meta.save": _("Save the metadata"),
    "meta.edit": _("Edit the metadata or delete the capture"),
    "meta.cancel": _("Cancel"),
    "meta.delete": _("Delete the capture"),
    "meta.unchanged": _("Nothing changed."),
    "field.title": _("Title"),
    "field.performer_name": _("Performer (original script)"),
    "field.performer_romanized": _("Performer (romanized)"),
    "field.piece": _("Piece"),
    "field.genre": _("Genre code"),
    "field.place": _("Place"),
    "field.capture_date": _("Capture date"),
    "field.capture_system": _("Capture system"),
    "field.licence": _("Licence"),
    "field.citation": _("Citation"),
    "field.tags": _("Tags (comma-separated)"),
    "field.visibility": _("Visibility"),
    "field.notes": _("Notes"),
    "field.owner": _("Owner"),
    "field.file": _("Original file"),
    "field.uploaded": _("Uploaded (UTC)"),
    # downloads
    "download.none": _("The shown run has no boundaries yet."),
    "download.aria": _("Download the shown run's {what} as {as}"),
    "download.boundaries": _("boundaries"),
    "download.primitives": _("primitives"),
    # plots
    "plot.speed": _("{point} speed"),
    "plot.stepSpeed": _("{point} step speed"),
    "plot.rotation": _("{point} rotation"),
    "plot.aria": _("{part}: speed, step speed, rotation"),
    # generic
    "word.or": _(" or "),
    "error.network": _("The server did not answer (network error)."),
    "error.status": _("The server answered {status}."),
}


# Texts the server sends in English (reasons from the core, API errors), matched by a
# regular expression (JavaScript syntax) and put into the active language by the page
# (frontend/src/i18n.js `serverText`): {1}, {2} are the groups; a group that is a body
# role ("head", "right_hand or left_hand") is translated with the role.* messages, and
# a group that is itself a server text is translated in turn.
SERVER_TEXTS: list[tuple[str, Any]] = [
    (
        r"^no joint or marker is mapped to (.+?): (.+)$",
        _("no joint or marker is mapped to {1}: {2}"),
    ),
    (r"^no joint or marker is mapped to (.+)$", _("no joint or marker is mapped to {1}")),
    (r"^the waist (.+) has no valid sample$", _("the waist {1} has no valid sample")),
    (r"^(.+) \((.+)\) has no valid sample$", _("{1} ({2}) has no valid sample")),
    (r"^no valid sample$", _("no valid sample")),
    (r"^fewer than 2 frames$", _("fewer than 2 frames")),
    (r"^the run has no boundaries for this part$", _("the run has no boundaries for this part")),
    (
        r"^marker map '(.+)' has no (.+) point \(or none of its markers is in the file\); .*$",
        _(
            "the marker map {1} has no {2} point (or none of its markers is in the file): map the part's markers"
        ),
    ),
    (
        r"^(.+): the same bytes were uploaded before as capture (\S+)$",
        _("{1}: the same bytes were uploaded before as capture {2}"),
    ),
    (
        r"^(.+): an AMC motion file needs its ASF skeleton \(field 'asf'\)$",
        _("{1}: an AMC motion file needs its ASF skeleton (field 'asf')"),
    ),
    (
        r"^(.+): an ASF file is a skeleton only; upload the AMC motion file, with this ASF in"
        r" the field 'asf'$",
        _(
            "{1}: an ASF file is a skeleton only; upload the AMC motion file, with this ASF in the field 'asf'"
        ),
    ),
    (
        r"^(.+): (\d+) bytes is over the limit of (\d+) bytes$",
        _("{1}: {2} bytes is over the limit of {3} bytes"),
    ),
    (
        r"^(.+): unsupported file type (.+); expected one of (.+)$",
        _("{1}: unsupported file type {2}; expected one of {3}"),
    ),
    (r"^Authentication credentials were not provided\.$", _("Sign in first.")),
    (r"^You do not have permission to perform this action\.$", _("You may not do this.")),
    (r"^Not found\.?$", _("Not found.")),
    (r"^network error.*$", _("The server did not answer (network error).")),
    (r"^HTTP (\d+)$", _("The server answered {1}.")),
]


def server_texts() -> list[list[str]]:
    """[pattern, template] pairs in the active language (embedded in every page)."""
    return [[pattern, str(template)] for pattern, template in SERVER_TEXTS]


def catalogue() -> dict[str, str]:
    """The catalogue in the active language."""
    return {key: str(value) for key, value in MESSAGES.items()}
