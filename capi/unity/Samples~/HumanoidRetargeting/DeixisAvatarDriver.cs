// Sample: drives a Humanoid character in this scene as the remote avatar of
// the local user. Each frame it feeds the user's tracked head, wrist and
// index fingertip (Unity world = the user's room, Convention.Model: Unity's
// own axes and metres) and the two targets to deixis, asks for the avatar's
// pose at the display time, and turns the character's bones
// (Animator.GetBoneTransform) to the avatar's joints.
//
// Bone map: deixis joint -> HumanBodyBones, as ik/rigs/unity_humanoid.json
// (Spine1 -> Chest, Spine2 -> UpperChest, RightArm -> RightUpperArm, ...).
// Unmapped bones (legs, other fingers, eyes) keep their rotation relative to
// their parent and so follow it.
//
// Rest-pose correction ("align"): at Start the character's bones are read in
// its rest pose (whatever it is: T-pose, A-pose). At the first pose, the
// deixis skeleton's rest pose (arms hanging) is rebuilt from the joints'
// rigid offsets, and each bone gets the shortest-arc turn that takes its rest
// direction (bone -> mapped child bone) onto its joint's rest direction; a
// bone without a mapped child turns with its parent. Per frame a bone's world
// rotation is the joint's world rotation times that constant correction.
//
// The character stands (at Start, before any animation, in its rest pose)
// where the avatar should be; deixis's avatar root is its eyes (the eye
// bones, or 8 cm above the head bone), with the transform's heading. Only rotations are
// set: the character keeps its own proportions, so its fingertip lands where
// its arm puts it (within a few cm of the network's fingertip for adult
// proportions). No Animator Controller should animate the upper body, or it
// is overwritten here in LateUpdate.
using System;
using System.Collections.Generic;
using Deixis;
using UnityEngine;

[DisallowMultipleComponent]
public sealed class DeixisAvatarDriver : MonoBehaviour
{
    [Header("The local user (tracked, in this room)")]
    [Tooltip("Between the eyes, looking forward (e.g. the XR camera).")]
    public Transform userHead;
    [Tooltip("The pointing hand's wrist: fingers along its right (+x) axis, +y out of the back of the hand.")]
    public Transform userWrist;
    [Tooltip("The pointing hand's index fingertip.")]
    public Transform userIndexTip;
    [Tooltip("What the user points at or touches, in the user's room.")]
    public Transform userTarget;

    [Header("The avatar (the remote room)")]
    [Tooltip("A Humanoid character; its transform stands where the avatar stands.")]
    public Animator avatarAnimator;
    [Tooltip("The object in the avatar's room that corresponds to the user's target.")]
    public Transform avatarTarget;

    [Header("Settings")]
    public float userHeightM = 1.70f;
    [Tooltip("0: the user's height.")]
    public float avatarHeightM = 0f;
    public Deixis.Hand userHand = Deixis.Hand.Right;
    public Deixis.Mode mode = Deixis.Mode.Automatic;
    public IkSolver ikSolver = IkSolver.Ccd;
    [Tooltip("Optional weights (a .bytes TextAsset of a deixis .bin); empty: the built-in model.")]
    public TextAsset weights;
    [Tooltip("The avatar is shown this far in the past, so that the pose is interpolated between network frames (30 fps).")]
    public float displayDelayS = 1f / 30f;

    // One mapped joint: its HumanBodyBones, its parent joint, and the children
    // whose bones give its direction, in order of preference.
    struct JointMap
    {
        public string joint, parent;
        public HumanBodyBones bone;
        public string[] directionChildren;
        public JointMap(string joint, string parent, HumanBodyBones bone, params string[] directionChildren)
        {
            this.joint = joint; this.parent = parent; this.bone = bone; this.directionChildren = directionChildren;
        }
    }

    // Parents first (world rotations are set in this order). Names: ik/default_skeleton.hpp.
    static readonly JointMap[] Map =
    {
        new JointMap("Hips", null, HumanBodyBones.Hips, "Spine"),
        new JointMap("Spine", "Hips", HumanBodyBones.Spine, "Spine1", "Spine2", "Neck"),
        new JointMap("Spine1", "Spine", HumanBodyBones.Chest, "Spine2", "Neck"),
        new JointMap("Spine2", "Spine1", HumanBodyBones.UpperChest, "Neck"),
        new JointMap("Neck", "Spine2", HumanBodyBones.Neck, "Head"),
        new JointMap("Head", "Neck", HumanBodyBones.Head),
        new JointMap("RightShoulder", "Spine2", HumanBodyBones.RightShoulder, "RightArm"),
        new JointMap("RightArm", "RightShoulder", HumanBodyBones.RightUpperArm, "RightForeArm"),
        new JointMap("RightForeArm", "RightArm", HumanBodyBones.RightLowerArm, "RightHand"),
        new JointMap("RightHand", "RightForeArm", HumanBodyBones.RightHand, "RightHandIndex1", "RightHand_End"),
        new JointMap("RightHandIndex1", "RightHand", HumanBodyBones.RightIndexProximal, "RightHandIndex2"),
        new JointMap("RightHandIndex2", "RightHandIndex1", HumanBodyBones.RightIndexIntermediate, "RightHandIndex3"),
        new JointMap("RightHandIndex3", "RightHandIndex2", HumanBodyBones.RightIndexDistal),
        new JointMap("LeftShoulder", "Spine2", HumanBodyBones.LeftShoulder, "LeftArm"),
        new JointMap("LeftArm", "LeftShoulder", HumanBodyBones.LeftUpperArm, "LeftForeArm"),
        new JointMap("LeftForeArm", "LeftArm", HumanBodyBones.LeftLowerArm, "LeftHand"),
        new JointMap("LeftHand", "LeftForeArm", HumanBodyBones.LeftHand, "LeftHandIndex1", "LeftHand_End"),
        new JointMap("LeftHandIndex1", "LeftHand", HumanBodyBones.LeftIndexProximal, "LeftHandIndex2"),
        new JointMap("LeftHandIndex2", "LeftHandIndex1", HumanBodyBones.LeftIndexIntermediate, "LeftHandIndex3"),
        new JointMap("LeftHandIndex3", "LeftHandIndex2", HumanBodyBones.LeftIndexDistal),
    };
    // Direction-only end sites: the bone standing for them (ik/rigs/unity_humanoid.json).
    static readonly Dictionary<string, HumanBodyBones> EndSites = new Dictionary<string, HumanBodyBones>
    {
        { "RightHand_End", HumanBodyBones.RightMiddleProximal },
        { "LeftHand_End", HumanBodyBones.LeftMiddleProximal },
    };

    Deixis.Avatar avatar;
    Effectors effectors;
    float[] worldRotations, worldPositions;
    Dictionary<string, int> jointIndex;
    // Per Map entry: the character's bone (null when the rig lacks it or
    // deixis lacks the joint), its rest world rotation, and the correction.
    Transform[] bones;
    Quaternion[] restRotation, correction;
    Vector3[] restPosition;
    Dictionary<HumanBodyBones, Vector3> restBonePosition;
    bool calibrated;
    int refusedSamples;

    public Deixis.Avatar DeixisAvatar { get { return avatar; } }
    /// <summary>Samples deixis refused (NaN, time going back, bad rotation) since Start.</summary>
    public int RefusedSamples { get { return refusedSamples; } }

    void Start()
    {
        if (!avatarAnimator || !avatarAnimator.isHuman)
        {
            Debug.LogError("DeixisAvatarDriver: avatarAnimator must be a Humanoid Animator", this);
            enabled = false;
            return;
        }
        Transform root = avatarAnimator.transform;
        // The rig's rest pose, read now (the character as imported).
        bones = new Transform[Map.Length];
        restRotation = new Quaternion[Map.Length];
        restPosition = new Vector3[Map.Length];
        restBonePosition = new Dictionary<HumanBodyBones, Vector3>();
        for (int i = 0; i < Map.Length; ++i)
        {
            bones[i] = avatarAnimator.GetBoneTransform(Map[i].bone);
            if (bones[i]) { restRotation[i] = bones[i].rotation; restPosition[i] = bones[i].position; }
        }
        foreach (var end in EndSites)
        {
            Transform t = avatarAnimator.GetBoneTransform(end.Value);
            if (t) restBonePosition[end.Value] = t.position;
        }

        var settings = AvatarSettings.Default();
        settings.convention = Convention.Model;  // Unity's axes are the model's
        settings.userHeightM = userHeightM;
        settings.avatarHeightM = avatarHeightM;
        settings.userHand = userHand;
        settings.mode = mode;
        settings.ikSolver = ikSolver;
        // deixis's avatar root: the eyes of the standing avatar, with the character's heading.
        Vector3 eyes = EyePosition();
        settings.avatarRoot = new RootPlacement(eyes.x, eyes.y, eyes.z, root.eulerAngles.y);
        try
        {
            using (Model model = weights ? Model.LoadMemory(weights.bytes) : Model.LoadDefault())
                avatar = new Deixis.Avatar(model, settings);  // the avatar keeps the model alive
        }
        catch (DeixisException e)
        {
            Debug.LogError("DeixisAvatarDriver: " + e.Message, this);
            enabled = false;
            return;
        }
        catch (DllNotFoundException e)
        {
            Debug.LogError("DeixisAvatarDriver: libdeixis not found (Plugins/x86_64 or Plugins/Android/arm64-v8a): " + e.Message, this);
            enabled = false;
            return;
        }
        jointIndex = new Dictionary<string, int>();
        for (int j = 0; j < avatar.JointCount; ++j) jointIndex[avatar.JointName(j)] = j;
        for (int i = 0; i < Map.Length; ++i)
            if (!jointIndex.ContainsKey(Map[i].joint)) bones[i] = null;
        worldRotations = new float[4 * avatar.JointCount];
        worldPositions = new float[3 * avatar.JointCount];
        correction = new Quaternion[Map.Length];
    }

    Vector3 EyePosition()
    {
        Transform l = avatarAnimator.GetBoneTransform(HumanBodyBones.LeftEye);
        Transform r = avatarAnimator.GetBoneTransform(HumanBodyBones.RightEye);
        if (l && r) return 0.5f * (l.position + r.position);
        Transform head = avatarAnimator.GetBoneTransform(HumanBodyBones.Head);
        return head.position + avatarAnimator.transform.up * 0.08f;  // about the eyes above a head bone at the skull's base
    }

    void LateUpdate()
    {
        if (avatar == null) return;
        double now = Time.unscaledTimeAsDouble;  // strictly increasing, also while the game is paused
        if (userHead && userWrist && userIndexTip && userTarget && avatarTarget)
        {
            Status s = avatar.StepFrame(now, new PoseData(userHead.position, userHead.rotation),
                                        new PoseData(userWrist.position, userWrist.rotation), userIndexTip.position,
                                        userTarget.position, avatarTarget.position);
            if (s < Status.Ok) ++refusedSamples;  // a tracking glitch: the sample was dropped
        }
        if (!avatar.PoseAt(now - displayDelayS, ref effectors, null, worldRotations, worldPositions)) return;
        if (!calibrated) Calibrate();
        for (int i = 0; i < Map.Length; ++i)
        {
            if (!bones[i]) continue;
            int j = jointIndex[Map[i].joint];
            bones[i].rotation = WorldRotation(j) * correction[i];
        }
    }

    Quaternion WorldRotation(int j)
    {
        return new Quaternion(worldRotations[4 * j], worldRotations[4 * j + 1], worldRotations[4 * j + 2], worldRotations[4 * j + 3]);
    }

    Vector3 WorldPosition(int j)
    {
        return new Vector3(worldPositions[3 * j], worldPositions[3 * j + 1], worldPositions[3 * j + 2]);
    }

    // The deixis rest pose from the first pose: a joint's offset in its
    // parent's frame is rigid, inverse(R_parent) (p_joint - p_parent); at rest
    // every joint's world rotation is the avatar root's.
    void Calibrate()
    {
        Quaternion rootRotation = Quaternion.Euler(0f, avatarAnimator.transform.eulerAngles.y, 0f);
        var restJoint = new Dictionary<string, Vector3>();
        // Every deixis joint, parents first: Map covers the chains; end sites and unmapped tips are offsets of a mapped parent.
        foreach (JointMap m in Map) RestPosition(m.joint, rootRotation, restJoint);
        foreach (string end in new[] { "RightHand_End", "LeftHand_End", "RightHandIndex4", "LeftHandIndex4" })
            RestPosition(end, rootRotation, restJoint);

        var turn = new Quaternion[Map.Length];
        for (int i = 0; i < Map.Length; ++i)
        {
            turn[i] = Quaternion.identity;
            bool found = false;
            if (bones[i])
                foreach (string child in Map[i].directionChildren)
                {
                    Vector3 rigChild;
                    if (!restJoint.ContainsKey(child) || !RigRestPosition(child, out rigChild)) continue;
                    turn[i] = Quaternion.FromToRotation(rigChild - restPosition[i], restJoint[child] - restJoint[Map[i].joint]);
                    found = true;
                    break;
                }
            if (!found && Map[i].parent != null) turn[i] = turn[Index(Map[i].parent)];  // turns with its parent
            // At the deixis rest pose the joint's world rotation is rootRotation: the bone then stands turned by `turn`.
            correction[i] = Quaternion.Inverse(rootRotation) * turn[i] * restRotation[i];
        }
        calibrated = true;
    }

    void RestPosition(string joint, Quaternion rootRotation, Dictionary<string, Vector3> rest)
    {
        int j;
        if (rest.ContainsKey(joint) || !jointIndex.TryGetValue(joint, out j)) return;
        string parent = ParentOf(joint);
        int p;
        if (parent == null || !jointIndex.TryGetValue(parent, out p))
        {
            rest[joint] = WorldPosition(j);  // the root joint: where it is
            return;
        }
        RestPosition(parent, rootRotation, rest);
        Vector3 offset = Quaternion.Inverse(WorldRotation(p)) * (WorldPosition(j) - WorldPosition(p));
        rest[joint] = rest[parent] + rootRotation * offset;
    }

    static string ParentOf(string joint)
    {
        foreach (JointMap m in Map)
            if (m.joint == joint) return m.parent;
        switch (joint)
        {
            case "RightHand_End": return "RightHand";
            case "LeftHand_End": return "LeftHand";
            case "RightHandIndex4": return "RightHandIndex3";
            case "LeftHandIndex4": return "LeftHandIndex3";
        }
        return null;
    }

    static int Index(string joint)
    {
        for (int i = 0; i < Map.Length; ++i)
            if (Map[i].joint == joint) return i;
        return -1;
    }

    // The rig's rest position of the bone standing for a deixis joint.
    bool RigRestPosition(string joint, out Vector3 position)
    {
        int i = Index(joint);
        if (i >= 0 && bones[i]) { position = restPosition[i]; return true; }
        HumanBodyBones end;
        if (EndSites.TryGetValue(joint, out end) && restBonePosition.TryGetValue(end, out position)) return true;
        position = Vector3.zero;
        return false;
    }

    void OnDestroy()
    {
        if (avatar != null) avatar.Dispose();
        avatar = null;
    }
}
